# GoogleTest for the host comes from Debian's libgtest-dev. For a cross build it is compiled
# from Debian's googletest sources (/usr/src/googletest) with the target compiler, and exposed
# under the same target names, so suites are written once: link GTest::gtest_main (or
# GTest::gtest / GTest::gmock) and call gtest_discover_tests(<target> DISCOVERY_MODE PRE_TEST).
# Under a cross build ctest runs the binaries (and the test discovery) through
# CMAKE_CROSSCOMPILING_EMULATOR, i.e. qemu-arm / qemu-aarch64.
if(CMAKE_CROSSCOMPILING)
  set(PAMPC_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH
      "GoogleTest sources compiled for the target in cross builds")
  if(NOT EXISTS ${PAMPC_GTEST_SOURCE_DIR}/CMakeLists.txt)
    message(FATAL_ERROR "GoogleTest sources not found in ${PAMPC_GTEST_SOURCE_DIR}: "
                        "install the Debian package 'googletest' (toolchain/setup-host.sh does)")
  endif()
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  find_package(Threads REQUIRED)
  add_subdirectory(${PAMPC_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL)
  foreach(lib gtest gtest_main gmock gmock_main)
    if(NOT TARGET GTest::${lib})
      add_library(GTest::${lib} ALIAS ${lib})
    endif()
  endforeach()
  # Legacy names of CMake's FindGTest.
  if(NOT TARGET GTest::GTest)
    add_library(GTest::GTest ALIAS gtest)
    add_library(GTest::Main ALIAS gtest_main)
  endif()
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# Tests run by an emulator (qemu-user, ten times slower or more): soak loops run a tenth of
# their iterations there (tests/support/sanitizer.hpp, soakIterations).
if(CMAKE_CROSSCOMPILING)
  add_compile_definitions(PAMPC_TEST_EMULATED=1)
endif()

add_subdirectory(support)
# Each suite lives in its own folder with its own CMakeLists.txt (one level only). Host-only
# suites (Ipopt, Bullet, sockets, threads/timing) start with
#   if(CMAKE_CROSSCOMPILING) return() endif()
# PAMPC_TEST_SUITES (e.g. -DPAMPC_TEST_SUITES="rules;model") restricts the build to those
# folders, for working on a few suites while another one does not build; empty = all.
set(PAMPC_TEST_SUITES "" CACHE STRING "Test folders to build (empty: all)")
file(GLOB _suite_cmake ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${_suite_cmake})
  get_filename_component(d ${f} DIRECTORY)
  get_filename_component(suite ${d} NAME)
  if(suite STREQUAL "support")
    continue()
  endif()
  if(PAMPC_TEST_SUITES AND NOT suite IN_LIST PAMPC_TEST_SUITES)
    continue()
  endif()
  add_subdirectory(${d})
endforeach()
