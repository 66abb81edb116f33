# pampc-timing (host and cross): wall-clock statistics of the SQP-RTI tick, see pampc_timing.cpp.
find_package(Threads REQUIRED)
add_executable(pampc-timing pampc_timing.cpp)
target_link_libraries(pampc-timing PRIVATE pampc_firmware pampc_host_rules Threads::Threads)
target_compile_definitions(pampc-timing PRIVATE PAMPC_STRINGIFY_SCALAR="${PAMPC_SCALAR}")

# Host-only smoke tests of the tool itself (timing numbers are not asserted: they belong to the
# machine). Under cross-compiling the binary would run under qemu, slowly; skip it there.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME PampcTiming.JsonHasEveryContractKeyWithFiniteOrderedStatistics
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_timing_json.py
                   $<TARGET_FILE:pampc-timing> --iterations 200 --json)
  add_test(NAME PampcTiming.RunsWithOneMemoryBoundLoadWorker
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_timing_json.py
                   $<TARGET_FILE:pampc-timing> --load 1 --load-kind memory --iterations 100 --json)
  add_test(NAME PampcTiming.RunsWithMemoryLoadAndHistogramInTextOutput
           COMMAND $<TARGET_FILE:pampc-timing> --load 1 --load-kind memory --iterations 100)
  set_tests_properties(PampcTiming.RunsWithMemoryLoadAndHistogramInTextOutput PROPERTIES
                       PASS_REGULAR_EXPRESSION "histogram of total")
endif()
