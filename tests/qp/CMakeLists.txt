# Structured QP solver: dense-KKT cross-checks, warm start, bad inputs, heap use.
add_executable(qp_tests riccati_qp_dense_test.cpp riccati_qp_behaviour_test.cpp riccati_stage_test.cpp)
target_link_libraries(qp_tests PRIVATE pampc_firmware GTest::gtest_main)
gtest_discover_tests(qp_tests DISCOVERY_MODE PRE_TEST)

add_executable(qp_alloc_tests riccati_qp_alloc_test.cpp)
target_link_libraries(qp_alloc_tests PRIVATE pampc_firmware pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(qp_alloc_tests DISCOVERY_MODE PRE_TEST)
