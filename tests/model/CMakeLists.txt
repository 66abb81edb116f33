add_executable(model_tests quaternion_test.cpp dynamics_test.cpp camera_projection_test.cpp
                           perception_residual_test.cpp rk4_step_test.cpp
                           eigen_exact_float_test.cpp)
target_link_libraries(model_tests PRIVATE pampc_firmware_rules GTest::gtest_main)
gtest_discover_tests(model_tests DISCOVERY_MODE PRE_TEST)
