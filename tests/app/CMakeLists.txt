# The firmware app (FlightAppT) against HAL test doubles. Built with the firmware rules
# (it links pampc_firmware), so the app template itself is checked under them.
add_executable(app_tests flight_app_test.cpp operator_modes_test.cpp)
target_link_libraries(app_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(app_tests DISCOVERY_MODE PRE_TEST)

# FlightApp<S> with the control helper's controllers (once they are in the tree).
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/control/pampc_controller.hpp)
  add_executable(app_controller_tests flight_app_controller_test.cpp operator_flight_test.cpp parameter_protocol_test.cpp telemetry_test.cpp time_rebase_test.cpp)
  target_link_libraries(app_controller_tests PRIVATE pampc_firmware pampc_hal_linux pampc_alloc_counter GTest::gtest_main)
  gtest_discover_tests(app_controller_tests DISCOVERY_MODE PRE_TEST)
endif()
