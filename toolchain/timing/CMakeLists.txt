# pampc-timing (host and cross): wall-clock statistics of the SQP-RTI tick (synthetic or a SIL
# log.csv replay), see pampc_timing.cpp; instruction counts: instructions.sh (host, callgrind),
# instructions-armhf.sh (armhf under qemu-arm with toolchain/qemu-plugin, and host).
find_package(Threads REQUIRED)
add_executable(pampc-timing pampc_timing.cpp replay_log.cpp adversarial_set.cpp)
target_link_libraries(pampc-timing PRIVATE pampc_firmware pampc_host_rules Threads::Threads)
target_compile_definitions(pampc-timing PRIVATE PAMPC_STRINGIFY_SCALAR="${PAMPC_SCALAR}")

# The qemu-user instruction-counting plugin (a host library loaded by qemu-arm), used by
# instructions-armhf.sh to count the cross-built pampc-timing. Host builds only.
if(NOT CMAKE_CROSSCOMPILING AND NOT PAMPC_SANITIZE)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../qemu-plugin ${CMAKE_CURRENT_BINARY_DIR}/qemu-plugin)
endif()

# Host-only smoke tests of the tool itself (timing numbers are not asserted: they belong to the
# machine). Under cross-compiling the binary would run under qemu, slowly; skip it there.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME PampcTiming.JsonHasEveryContractKeyWithFiniteOrderedStatistics
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_timing_json.py
                   $<TARGET_FILE:pampc-timing> --iterations 200 --json)
  add_test(NAME PampcTiming.RunsWithOneMemoryBoundLoadWorker
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_timing_json.py
                   $<TARGET_FILE:pampc-timing> --load 1 --load-kind memory --iterations 100 --json)
  # The feedback phase's worst case (issue 15): caps held and a defined answer on every case of
  # the adversarial set, in both scalars (docs/worst-case.md has the figures).
  foreach(_scalar double float)
    add_test(NAME PampcTiming.AdversarialSetHoldsTheQpCapsWithDefinedAnswersIn_${_scalar}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_adversarial.py
                     $<TARGET_FILE:pampc-timing> --seeds 10 --scalar ${_scalar})
  endforeach()
  add_test(NAME PampcTiming.RunsWithMemoryLoadAndHistogramInTextOutput
           COMMAND $<TARGET_FILE:pampc-timing> --load 1 --load-kind memory --iterations 100)
  set_tests_properties(PampcTiming.RunsWithMemoryLoadAndHistogramInTextOutput PROPERTIES
                       PASS_REGULAR_EXPRESSION "histogram of total")

  # --replay: a checked-in SIL log (testdata/README.md says how it was recorded), and, where the
  # SIL is built, a run recorded by the test itself (catches a log.csv format change).
  add_test(NAME PampcTiming.ReplaysASilLogOneTickPerRowWithContractJsonAndClearErrors
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_replay.py
                   $<TARGET_FILE:pampc-timing>
                   ${CMAKE_CURRENT_SOURCE_DIR}/testdata/hover-to-hover-1.5s.log.csv)
  if(TARGET pampc-sil)
    add_test(NAME PampcTiming.ReplaysAFreshlyRecordedSilRun
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_replay.py
                     $<TARGET_FILE:pampc-timing> --record $<TARGET_FILE:pampc-sil>
                     ${PROJECT_SOURCE_DIR}/sim/scenarios/hover-to-hover.yaml)
  endif()

  # Instruction counts per phase (instructions-armhf.sh): well-formed, positive, total = prepare
  # + feedback exactly, identical in two runs (not in the sanitizer build: its counts mean
  # nothing and its shadow memory does not run under qemu-user). The host binary under qemu-x86_64 with our plugin
  # always; the armhf one too when PAMPC_TIMING_ARMHF_BINARY names a cross-built pampc-timing.
  set(PAMPC_TIMING_ARMHF_BINARY "" CACHE FILEPATH
      "Cross-built (armhf) pampc-timing for the instruction-count test (optional)")
  set(_insn_columns host-double-qemu)
  set(_insn_arm_args)
  if(PAMPC_TIMING_ARMHF_BINARY)
    list(APPEND _insn_columns armhf-float)
    set(_insn_arm_args --arm-binary ${PAMPC_TIMING_ARMHF_BINARY})
  endif()
  string(REPLACE ";" "," _insn_columns "${_insn_columns}")
  if(NOT PAMPC_SANITIZE)
    add_test(NAME PampcTiming.InstructionCountsPerPhaseArePositiveAdditiveAndDeterministic
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_instructions.py
                     ${CMAKE_CURRENT_SOURCE_DIR}/instructions-armhf.sh
                     --host-binary $<TARGET_FILE:pampc-timing>
                     --plugin $<TARGET_FILE:pampc_insn_count> ${_insn_arm_args}
                     --iterations 3 --columns ${_insn_columns})
  endif()
endif()

# Cross builds: their tests run under the emulator (CMAKE_CROSSCOMPILING_EMULATOR, qemu-arm /
# qemu-aarch64), where pampc-timing must say so: in the JSON and in one line on stderr.
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  add_test(NAME PampcTiming.SaysPlainlyThatItRunsUnderEmulation
           COMMAND pampc-timing --iterations 5 --json)
  set_tests_properties(PampcTiming.SaysPlainlyThatItRunsUnderEmulation PROPERTIES
                       PASS_REGULAR_EXPRESSION "\"emulated\": true")
  add_test(NAME PampcTiming.SaysEmulatedOnStderrInTextMode
           COMMAND pampc-timing --iterations 5)
  set_tests_properties(PampcTiming.SaysEmulatedOnStderrInTextMode PROPERTIES
                       PASS_REGULAR_EXPRESSION "EMULATED \\(")
endif()
