# Shared part of the cross toolchain files (included by armhf-snapdragon.cmake, aarch64.cmake
# after they set PAMPC_TARGET_TRIPLE / PAMPC_TARGET_SYSROOT).
#
# Libraries and headers come from the Debian cross sysroot only, so a host (x86) library can
# never be linked into a target binary by accident. Eigen is header-only and architecture
# independent: its package config is taken from the host on purpose.
set(CMAKE_FIND_ROOT_PATH ${PAMPC_TARGET_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 package config (header-only, host copy)")
