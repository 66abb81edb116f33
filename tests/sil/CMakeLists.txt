# SIL suites (host only: Bullet, yaml-cpp, wall-clock timing).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
if(NOT TARGET pampc_sim_core)
  return()
endif()

# The seeded evidence suites (perception, disturbed vehicle: many seeds each) fly the same SIL
# runner as the flight test and the fault campaign; the sanitizer build leaves them out
# (PAMPC_SIL_EVIDENCE_SUITES=OFF), where they would only repeat those code paths slowly.
option(PAMPC_SIL_EVIDENCE_SUITES "Build the seeded SIL evidence suites (perception, disturbed vehicle)" ON)

# Open-loop physics, camera, VIO model, scenarios: fast, no controller.
add_executable(sil_physics_test physics_test.cpp camera_vio_test.cpp scenario_test.cpp)
target_link_libraries(sil_physics_test PRIVATE pampc_sim_core GTest::gtest_main)
target_compile_definitions(sil_physics_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sil_physics_test DISCOVERY_MODE PRE_TEST)

# Closed loop: every scenario flown once per binary, results shared by the assertions.
if(PAMPC_SIL_CLOSED_LOOP AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/flight_test.cpp)
  add_executable(sil_flight_test flight_test.cpp)
  target_link_libraries(sil_flight_test PRIVATE pampc_sil_runner GTest::gtest)
  target_compile_definitions(sil_flight_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # ONE ctest entry for the whole binary (not gtest_discover_tests): discovery would start one
  # process per test and fly the shared scenarios again in each.
  add_test(NAME SilFlight.AllScenarios COMMAND sil_flight_test)
  set_tests_properties(SilFlight.AllScenarios PROPERTIES TIMEOUT 900)
endif()
if(PAMPC_SIL_CLOSED_LOOP AND PAMPC_SIL_EVIDENCE_SUITES)
  # Seeded perception evidence (PAMPC against the two-step baseline, a point far off the axis):
  # each test flies its own seeds, so the tests are discovered one by one.
  add_executable(sil_perception_test perception_test.cpp)
  target_link_libraries(sil_perception_test PRIVATE pampc_sil_runner GTest::gtest_main)
  target_compile_definitions(sil_perception_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_perception_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
  # A vehicle that is not the model (mass, wind) over seeds: at the default parameters (issue 12).
  add_executable(sil_disturbed_vehicle_test disturbed_vehicle_test.cpp)
  target_link_libraries(sil_disturbed_vehicle_test PRIVATE pampc_sil_runner GTest::gtest_main)
  target_compile_definitions(sil_disturbed_vehicle_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_disturbed_vehicle_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
  add_executable(sil_disturbed_vehicle_float_test disturbed_vehicle_test.cpp)
  target_link_libraries(sil_disturbed_vehicle_float_test PRIVATE pampc_sil_runner_float GTest::gtest_main)
  target_compile_definitions(sil_disturbed_vehicle_float_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_disturbed_vehicle_float_test DISCOVERY_MODE PRE_TEST TEST_PREFIX "Float."
                       PROPERTIES TIMEOUT 600)
endif()
if(PAMPC_SIL_CLOSED_LOOP)
  # Every fault type over a few seeds (sim/eval/faults.py flies the 100-seed campaign; issue 15).
  add_executable(sil_fault_campaign_test fault_campaign_test.cpp)
  target_link_libraries(sil_fault_campaign_test PRIVATE pampc_sil_runner GTest::gtest_main)
  target_compile_definitions(sil_fault_campaign_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_fault_campaign_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600)
endif()
if(PAMPC_SIL_CLOSED_LOOP AND PAMPC_SIL_EVIDENCE_SUITES)
  # Latency compensation from the time of validity against none and the constant one, 30 ms of
  # estimate latency and 20 ms of actuation delay (issue 12; docs/latency.md): a few seconds, but
  # 133 s each under the sanitizers (CI of 0d0f497), where the controller tests cover its paths.
  add_executable(sil_latency_test latency_test.cpp)
  target_link_libraries(sil_latency_test PRIVATE pampc_sil_runner GTest::gtest_main)
  target_compile_definitions(sil_latency_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_latency_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 300)
  add_executable(sil_latency_float_test latency_test.cpp)
  target_link_libraries(sil_latency_float_test PRIVATE pampc_sil_runner_float GTest::gtest_main)
  target_compile_definitions(sil_latency_float_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_latency_float_test DISCOVERY_MODE PRE_TEST TEST_PREFIX "Float."
                       PROPERTIES TIMEOUT 300)
endif()
if(PAMPC_SIL_CLOSED_LOOP AND PAMPC_SIL_EVIDENCE_SUITES)
  # the same claims with the firmware in float, the board's scalar
  add_executable(sil_perception_float_test perception_test.cpp)
  target_link_libraries(sil_perception_float_test PRIVATE pampc_sil_runner_float GTest::gtest_main)
  target_compile_definitions(sil_perception_float_test PRIVATE PAMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sil_perception_float_test DISCOVERY_MODE PRE_TEST TEST_PREFIX "Float."
                       PROPERTIES TIMEOUT 600)
endif()

# valgrind memcheck of one SIL flight with the firmware in float (the board's build), through
# the first faults of circle-2ms-faults (estimate NaN at 5 s): no memory error and no leak, or
# the test fails (issue 15). Not in the sanitizer build: ASan and valgrind do not mix.
find_program(PAMPC_VALGRIND valgrind)
if(PAMPC_VALGRIND AND NOT PAMPC_SANITIZE AND TARGET pampc-sil-float)
  add_test(NAME Memcheck.OneSilFlightInFloatHasNoMemoryErrorAndNoLeak
           COMMAND ${PAMPC_VALGRIND} --quiet --error-exitcode=3 --leak-check=full
                   --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect
                   $<TARGET_FILE:pampc-sil-float>
                   --scenario ${PROJECT_SOURCE_DIR}/sim/scenarios/circle-2ms-faults.yaml
                   --set duration_s=5.5 --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/memcheck-flight)
  set_tests_properties(Memcheck.OneSilFlightInFloatHasNoMemoryErrorAndNoLeak
                       PROPERTIES LABELS "memcheck" TIMEOUT 900)
endif()
