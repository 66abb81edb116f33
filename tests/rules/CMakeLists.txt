# The firmware rules, enforced (see README.md "Firmware rules"):
#  1. symbol check: nm over libpampc_firmware.a finds no heap / exception / RTTI / I/O / clock
#     symbol (toolchain/check-firmware-symbols.sh, with the target's nm in cross builds);
#  2. proof that the check can fail: deliberately bad fixture libraries are flagged, a clean
#     fixture passes;
#  3. runtime allocation counter around the model's hot functions (and proof it counts);
#  4. Eigen's runtime malloc guard around the same hot functions;
#  5. the include layers of DESIGN.md (toolchain/check-include-layers.py: sim -> hal -> firmware,
#     the HAL's interfaces on the firmware's messages only), and proof that the check can fail.
set(_check ${PROJECT_SOURCE_DIR}/toolchain/check-firmware-symbols.sh)
if(NOT CMAKE_NM)
  message(FATAL_ERROR "CMAKE_NM is not set: the firmware symbol check needs nm")
endif()

# -- 1. the real firmware library
add_test(NAME FirmwareRules.FirmwareLibraryUsesNoHeapExceptionsRttiIoOrClocks
         COMMAND bash ${_check} ${CMAKE_NM} $<TARGET_FILE:pampc_firmware>)

# -- 2. fixtures (built by `all`, never linked into anything)
add_library(pampc_rules_fixture_clean STATIC fixtures/clean_fixture.cpp)
target_link_libraries(pampc_rules_fixture_clean PRIVATE pampc_firmware_rules)
add_library(pampc_rules_fixture_vector STATIC fixtures/vector_member_fixture.cpp)
target_link_libraries(pampc_rules_fixture_vector PRIVATE pampc_firmware_rules)
add_library(pampc_rules_fixture_dynamic_eigen STATIC fixtures/dynamic_eigen_fixture.cpp)
target_link_libraries(pampc_rules_fixture_dynamic_eigen PRIVATE pampc_firmware_rules)
add_library(pampc_rules_fixture_host_habits STATIC fixtures/host_habits_fixture.cpp)
target_link_libraries(pampc_rules_fixture_host_habits PRIVATE pampc_host_rules)
target_compile_options(pampc_rules_fixture_host_habits PRIVATE -fexceptions -frtti)

add_test(NAME FirmwareRules.SymbolCheckPassesOnCleanFirmwareStyleCode
         COMMAND bash ${_check} ${CMAKE_NM} $<TARGET_FILE:pampc_rules_fixture_clean>)
# Plain mode must exit non-zero on bad code...
add_test(NAME FirmwareRules.SymbolCheckFailsOnAVectorMemberInFirmwareCode
         COMMAND bash ${_check} ${CMAKE_NM} $<TARGET_FILE:pampc_rules_fixture_vector>)
set_tests_properties(FirmwareRules.SymbolCheckFailsOnAVectorMemberInFirmwareCode
                     PROPERTIES WILL_FAIL TRUE)
# ...and for the right reason (--expect passes only when those categories are found, so a
# crash of the script cannot pass for a detection).
add_test(NAME FirmwareRules.SymbolCheckFindsHeapUseOfAVectorMember
         COMMAND bash ${_check} --expect heap,exceptions ${CMAKE_NM}
                 $<TARGET_FILE:pampc_rules_fixture_vector>)
add_test(NAME FirmwareRules.SymbolCheckFindsADynamicEigenMatrix
         COMMAND bash ${_check} --expect heap ${CMAKE_NM}
                 $<TARGET_FILE:pampc_rules_fixture_dynamic_eigen>)
add_test(NAME FirmwareRules.SymbolCheckFindsThrowRttiIoClockAndStringUse
         COMMAND bash ${_check} --expect exceptions,rtti,io,clock,heap ${CMAKE_NM}
                 $<TARGET_FILE:pampc_rules_fixture_host_habits>)
set_tests_properties(
  FirmwareRules.FirmwareLibraryUsesNoHeapExceptionsRttiIoOrClocks
  FirmwareRules.SymbolCheckPassesOnCleanFirmwareStyleCode
  FirmwareRules.SymbolCheckFailsOnAVectorMemberInFirmwareCode
  FirmwareRules.SymbolCheckFindsHeapUseOfAVectorMember
  FirmwareRules.SymbolCheckFindsADynamicEigenMatrix
  FirmwareRules.SymbolCheckFindsThrowRttiIoClockAndStringUse
  PROPERTIES LABELS "rules")

# -- 3. runtime allocation counter (built like a firmware consumer: firmware rules apply)
add_executable(allocation_counter_test allocation_counter_test.cpp)
target_link_libraries(allocation_counter_test PRIVATE pampc_firmware pampc_alloc_counter
                                                      GTest::gtest_main)
gtest_discover_tests(allocation_counter_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "rules")

# -- 4. Eigen runtime malloc guard: compiles the model headers itself, without EIGEN_NO_MALLOC
add_executable(eigen_malloc_guard_test eigen_malloc_guard_test.cpp)
target_include_directories(eigen_malloc_guard_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(eigen_malloc_guard_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(eigen_malloc_guard_test PRIVATE -Wall -Wextra -Werror)
target_link_libraries(eigen_malloc_guard_test PRIVATE Eigen3::Eigen GTest::gtest_main)
gtest_discover_tests(eigen_malloc_guard_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "rules")

# -- 5. include layers (source check: the same in every build, cross builds included)
add_test(NAME FirmwareRules.IncludesFollowTheLayers
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/toolchain/check-include-layers.py
                 --root ${PROJECT_SOURCE_DIR})
add_test(NAME FirmwareRules.IncludeLayerCheckFindsEachBrokenRuleOfItsFixture
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/toolchain/check-include-layers.py
                 --root ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/layers --expect 5)
