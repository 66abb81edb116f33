# Solver suite: RK4 sensitivities, SQP-RTI linearisation, status/fallback semantics, heap use,
# closed loop on the model. Runs cross-built under qemu too: keep it a few seconds natively.
add_executable(solver_tests integrator_test.cpp)
target_link_libraries(solver_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(solver_tests DISCOVERY_MODE PRE_TEST)
