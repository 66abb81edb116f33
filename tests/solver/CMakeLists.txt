# Solver suite: RK4 sensitivities, SQP-RTI linearisation, status/fallback semantics, heap use,
# closed loop on the model. Runs cross-built under qemu too: keep it a few seconds natively.
add_executable(solver_tests integrator_test.cpp sqp_rti_test.cpp)
target_link_libraries(solver_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(solver_tests DISCOVERY_MODE PRE_TEST)

# The linearisation checks use a TEST-ONLY dense QP (Eigen dynamic matrices): they are built
# without the firmware's EIGEN_NO_MALLOC rule (the solver headers are header-only). Host only:
# the dense KKT solves are too slow for the emulator runs.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_executable(solver_linearisation_tests linearisation_test.cpp)
target_link_libraries(solver_linearisation_tests PRIVATE pampc_host_rules GTest::gtest_main)
gtest_discover_tests(solver_linearisation_tests DISCOVERY_MODE PRE_TEST)
