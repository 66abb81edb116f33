# libFuzzer targets (clang only): the parameter file reader, the scenario reader, the MAVLink
# input path and the controller's tick. Built in the host-sanitize preset (clang, ASan + UBSan,
# -fsanitize=fuzzer-no-link everywhere so coverage reaches into the code under test).
# The test command runs each for a bounded number of executions (ctest label "fuzz"); longer
# runs on demand: toolchain/fuzz.sh TARGET [SECONDS] (docs/reliability.md).
if(CMAKE_CROSSCOMPILING OR NOT PAMPC_BUILD_FUZZ)
  return()
endif()

set(_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
function(pampc_fuzz_target name runs seed_dir)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  # A fresh corpus directory per run (libFuzzer writes new inputs into the first one); the
  # committed seeds are read only. -seed fixes the run, so a failure repeats.
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  add_test(NAME Fuzz.${name}
           COMMAND bash -c "rm -rf '${_corpus}' && mkdir -p '${_corpus}' && exec \"$0\" \"$@\""
                   $<TARGET_FILE:${name}> -runs=${runs} -seed=1 -max_len=4096
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${_corpus} ${seed_dir})
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 600)
endfunction()

pampc_fuzz_target(fuzz_board_params 30000 ${PROJECT_SOURCE_DIR}/toolchain/board
                  pampc_board_params pampc_firmware)
pampc_fuzz_target(fuzz_scenario 20000 ${PROJECT_SOURCE_DIR}/sim/scenarios pampc_sim_core)
pampc_fuzz_target(fuzz_mavlink 100000 ${_seeds}/mavlink pampc_mavlink)
# ~40 executions/s in this build (4 controller ticks each, every comparison instrumented)
pampc_fuzz_target(fuzz_controller 600 ${_seeds}/controller pampc_firmware)
