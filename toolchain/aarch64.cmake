# Cross toolchain for 64-bit ARM Linux boards (Debian arm64 / aarch64-linux-gnu), generic
# ARMv8-A tuning (NEON/ASIMD is part of the base architecture).
#
# Use: cmake --preset aarch64   (or -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64.cmake).
# Tests run through qemu-aarch64 with the Debian cross sysroot as the dynamic loader's root.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(PAMPC_TARGET_TRIPLE aarch64-linux-gnu)
set(PAMPC_TARGET_SYSROOT /usr/${PAMPC_TARGET_TRIPLE})

set(CMAKE_C_COMPILER ${PAMPC_TARGET_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${PAMPC_TARGET_TRIPLE}-g++)
set(CMAKE_AR ${PAMPC_TARGET_TRIPLE}-ar CACHE FILEPATH "")
set(CMAKE_NM ${PAMPC_TARGET_TRIPLE}-nm CACHE FILEPATH "")
set(CMAKE_RANLIB ${PAMPC_TARGET_TRIPLE}-ranlib CACHE FILEPATH "")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L ${PAMPC_TARGET_SYSROOT})

include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
