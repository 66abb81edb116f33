cmake_minimum_required(VERSION 3.25)
project(pampc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Floating-point type of the firmware build: float (the board's default) or double.
set(PAMPC_SCALAR "double" CACHE STRING "Scalar type of the firmware app: float or double")
set_property(CACHE PAMPC_SCALAR PROPERTY STRINGS float double)

option(PAMPC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PAMPC_BUILD_SIM "Build the Bullet software-in-the-loop rig (host only)" ON)
option(PAMPC_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(PAMPC_WITH_IPOPT "Build the Ipopt cross-check tests (host only)" ON)
# Host builds tuned for the dev machine's own CPU (-march=native: AVX2/FMA/AVX-512 where present),
# for wall-time figures only. Instruction counts (toolchain/timing/instructions.sh) and CI use
# the portable build: valgrind cannot run AVX-512 code, and counts must compare like for like.
option(PAMPC_NATIVE "Compile for the build machine's CPU (-march=native; host only)" OFF)
if(PAMPC_NATIVE AND NOT CMAKE_CROSSCOMPILING)
  add_compile_options(-march=native
    # GCC 12 reports 'may be used uninitialized' inside its own avx512fintrin.h when Eigen's
    # 8-wide reductions are inlined (a known false positive of the header's undefined-vector
    # idiom): keep it a warning in this build instead of an error.
    -Wno-error=maybe-uninitialized)
endif()
# Sanitizer build (preset host-sanitize, clang): AddressSanitizer + UndefinedBehaviorSanitizer on
# every target, the first report aborts (so a test fails). PAMPC_BUILD_FUZZ adds the libFuzzer
# targets of tests/fuzz and compiles everything with coverage for them (fuzzer-no-link).
option(PAMPC_SANITIZE "Compile and link everything with -fsanitize=address,undefined" OFF)
option(PAMPC_BUILD_FUZZ "Build the libFuzzer targets (clang only, with PAMPC_SANITIZE)" OFF)
if(PAMPC_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  # vptr and function off: both are RTTI-based. The firmware is compiled without RTTI, so the
  # dynamic-type check reports every call from host code into a firmware object with virtual
  # functions (seen on the parameter store: "invalid vptr"), and the function-type check emits
  # typeinfo for every function into the firmware library (the RTTI symbol check then fails).
  # C++ only: the one C target, the qemu instruction-count plugin, is loaded by an uninstrumented
  # qemu (and is not built in this configuration).
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-fsanitize=address,undefined;-fno-sanitize=vptr,function>"
                      "$<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=all;-fno-omit-frame-pointer>")
  add_link_options("$<$<LINK_LANGUAGE:CXX>:-fsanitize=address,undefined>")
endif()
if(PAMPC_BUILD_FUZZ AND NOT CMAKE_CROSSCOMPILING)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT PAMPC_SANITIZE)
    message(FATAL_ERROR "PAMPC_BUILD_FUZZ needs clang (libFuzzer) and PAMPC_SANITIZE=ON: use the "
                        "host-sanitize preset")
  endif()
  # The coverage libFuzzer steers by. The default instruments every comparison as well
  # (trace-cmp): thorough, but in the flattened kernels it is most of fuzz_controller's time.
  # The host-fuzz preset keeps edge counters only (docs/reliability.md, "Long runs").
  set(PAMPC_FUZZ_COVERAGE "-fsanitize=fuzzer-no-link" CACHE STRING
      "Coverage flags of every target in a PAMPC_BUILD_FUZZ build (a ;-list)")
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${PAMPC_FUZZ_COVERAGE}>")
endif()
# A cross build (toolchain/armhf-snapdragon.cmake, toolchain/aarch64.cmake) builds the firmware
# library and its unit suites only: the Bullet SIL, the benchmarks and the Ipopt cross-checks
# need host libraries that the cross sysroots do not have.
if(CMAKE_CROSSCOMPILING)
  set(PAMPC_BUILD_SIM OFF)
  set(PAMPC_BUILD_BENCH OFF)
  set(PAMPC_WITH_IPOPT OFF)
  message(STATUS "pampc: cross build for ${CMAKE_SYSTEM_PROCESSOR}: SIL, benchmarks and Ipopt suites off; "
                 "tests run through: ${CMAKE_CROSSCOMPILING_EMULATOR}")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Compile rules of firmware code: no exceptions, no RTTI, warnings are errors, and Eigen may
# not allocate (EIGEN_NO_MALLOC makes any dynamic Eigen allocation assert).
add_library(pampc_firmware_rules INTERFACE)
target_compile_options(pampc_firmware_rules INTERFACE
  -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Werror)
target_compile_definitions(pampc_firmware_rules INTERFACE EIGEN_NO_MALLOC EIGEN_NO_IO
  # Every product of fixed-size matrices uses Eigen's coefficient-based kernels, never the
  # cache-blocked GEMM/GEMV path: that path sizes a workspace that falls back to malloc (the
  # symbol check found malloc/free in the armhf build of the QP), and our matrices are far
  # below the sizes where blocking pays off.
  EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD=1000000)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # GoogleTest's TYPED_TEST_SUITE(Suite, Types) passes nothing to its variadic '...': clang's
  # -Wpedantic calls that a GNU extension (GCC does not warn).
  target_compile_options(pampc_firmware_rules INTERFACE -Wno-gnu-zero-variadic-macro-arguments)
endif()
target_include_directories(pampc_firmware_rules INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pampc_firmware_rules INTERFACE Eigen3::Eigen)

# Host-side rules: warnings on, exceptions allowed.
add_library(pampc_host_rules INTERFACE)
target_compile_options(pampc_host_rules INTERFACE -Wall -Wextra)
target_include_directories(pampc_host_rules INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pampc_host_rules INTERFACE Eigen3::Eigen)

add_subdirectory(firmware)
add_subdirectory(hal)
# Board report (toolchain/board-report.sh, tests/board): GCC writes each object's call graph with
# the stack frame of every function (a .ci file next to the .o) for the firmware library, the
# board I/O and pampc-board, so the report can sum the static worst-case stack of a control
# tick. Changes no generated code. On by default in cross builds (GCC only).
option(PAMPC_STACK_CALLGRAPH "Write -fcallgraph-info=su call graphs for the board report"
       ${CMAKE_CROSSCOMPILING})
if(PAMPC_STACK_CALLGRAPH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(_t pampc_firmware pampc_hal_linux pampc_mavlink pampc-board)
    if(TARGET ${_t})
      target_compile_options(${_t} PRIVATE -fcallgraph-info=su)
    endif()
  endforeach()
endif()
if(PAMPC_BUILD_SIM AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(sim)
endif()
if(PAMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(toolchain)
