# The firmware app (FlightAppT) against HAL test doubles. Built with the firmware rules
# (it links pampc_firmware), so the app template itself is checked under them.
add_executable(app_tests flight_app_test.cpp)
target_link_libraries(app_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(app_tests DISCOVERY_MODE PRE_TEST)
