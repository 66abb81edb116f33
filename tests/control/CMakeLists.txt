# Control suite: parameters, references, fallback law, body-rate loop + mixer (control_tests),
# and the PAMPC controller on the model (controller_tests, needs the OCP and the SQP solver).
# Typed suites over Types<float, double> are named Suite.Test<0> (float) and Suite.Test<1>
# (double) in ctest: test binaries are built without RTTI, so GoogleTest cannot print the type
# and the pretty names would collide (NO_PRETTY_TYPES).
add_executable(control_tests
  controller_params_test.cpp
  mixer_test.cpp
  body_rate_controller_test.cpp
  reference_generator_test.cpp
  poi_heading_test.cpp
  hover_hold_law_test.cpp
  disturbance_observer_test.cpp
  controller_policies_test.cpp)
target_link_libraries(control_tests PRIVATE pampc_firmware GTest::gtest_main)
gtest_discover_tests(control_tests DISCOVERY_MODE PRE_TEST NO_PRETTY_TYPES)

# The PAMPC controller on the model: fallback / recovery, hemisphere, closed loop with and
# without perception, heap use of the tick.
add_executable(controller_tests
  pampc_controller_test.cpp
  controller_closed_loop_test.cpp
  controller_offset_free_test.cpp
  rate_feedforward_test.cpp)
target_link_libraries(controller_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(controller_tests DISCOVERY_MODE PRE_TEST NO_PRETTY_TYPES)

# Latency compensation and K = 2 weighted points of interest (PampcController<double, 20, 2>
# is instantiated in this test only).
add_executable(controller_features_tests controller_latency_and_points_test.cpp)
target_link_libraries(controller_features_tests PRIVATE pampc_firmware GTest::gtest_main)
gtest_discover_tests(controller_features_tests DISCOVERY_MODE PRE_TEST NO_PRETTY_TYPES)
