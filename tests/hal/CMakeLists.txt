# HAL tests. The interface tests (ring, CSV) are plain; the linux loop /
# thread / timing tests are host-only.
add_executable(hal_interface_tests spsc_ring_test.cpp)
target_link_libraries(hal_interface_tests PRIVATE pampc_hal_interfaces pampc_host_rules GTest::gtest_main)
find_package(Threads REQUIRED)
target_link_libraries(hal_interface_tests PRIVATE Threads::Threads)
gtest_discover_tests(hal_interface_tests DISCOVERY_MODE PRE_TEST)

if(CMAKE_CROSSCOMPILING)
  return()
endif()

add_executable(hal_linux_tests rt_loop_test.cpp log_csv_test.cpp)
target_link_libraries(hal_linux_tests PRIVATE pampc_hal_linux GTest::gtest_main)
gtest_discover_tests(hal_linux_tests DISCOVERY_MODE PRE_TEST)

# The board executable on its stand-in I/O (exists once the controllers are in the tree).
if(TARGET pampc-board)
  add_test(NAME PampcBoard.RunsOneSecondOnStandInsWritingOneIdleCsvRowPerTick
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/board_smoke.sh $<TARGET_FILE:pampc-board>)
endif()
# ... and on the MAVLink/UDP I/O with no estimator on loopback: idle, no setpoints, exit 0.
if(TARGET pampc-board AND TARGET pampc_mavlink)
  add_test(NAME PampcBoard.RunsOneSecondOnMavlinkLoopbackIdleWithoutEstimateSendingNoSetpoints
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/board_smoke_mavlink.sh $<TARGET_FILE:pampc-board>)
endif()
