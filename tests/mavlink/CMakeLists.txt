# MAVLink board I/O: codec, PX4 adapter, UDP link, and the cross-check against node-mavlink.
if(NOT TARGET pampc_mavlink)
  return()  # hal/linux/mavlink not added (hal/linux/CMakeLists.txt lacks add_subdirectory(mavlink))
endif()

# Codec + PX4 adapter: pure code, also run cross-built under qemu (the board's byte order and
# float handling).
add_executable(mavlink_codec_tests codec_test.cpp px4_adapter_test.cpp time_sync_test.cpp)
target_link_libraries(mavlink_codec_tests PRIVATE pampc_mavlink pampc_alloc_counter GTest::gtest_main)
# The typed PX4-adapter suite is named Px4Adapter.Test<0> (float) / <1> (double): no RTTI in
# test binaries, so pretty type names would collide in ctest (NO_PRETTY_TYPES).
gtest_discover_tests(mavlink_codec_tests DISCOVERY_MODE PRE_TEST NO_PRETTY_TYPES)

# The rest is host only: sockets, processes, node/npm for the independent implementation.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

add_executable(mavlink_tests udp_board_io_test.cpp udp_board_io_stamps_test.cpp)
target_link_libraries(mavlink_tests PRIVATE pampc_mavlink pampc_alloc_counter GTest::gtest_main)
gtest_discover_tests(mavlink_tests DISCOVERY_MODE PRE_TEST)

# Cross-check against node-mavlink + mavlink-mappings (an independent implementation).
# Set-up: npm install into <build>/npm (fixture). If node/npm or the registry is missing, the
# set-up test FAILS and the cross-check is not run (reported as failed, never silently skipped).
add_executable(mavlink_crosscheck_tool crosscheck_tool.cpp)
target_link_libraries(mavlink_crosscheck_tool PRIVATE pampc_mavlink)

set(PAMPC_NPM_PREFIX ${CMAKE_BINARY_DIR}/npm)
add_test(NAME MavlinkCrosscheck.NpmSetup
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${PAMPC_NPM_PREFIX})
set_tests_properties(MavlinkCrosscheck.NpmSetup PROPERTIES FIXTURES_SETUP mavlink_npm TIMEOUT 300)
add_test(NAME MavlinkCrosscheck.AgainstNodeMavlink
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck.sh $<TARGET_FILE:mavlink_crosscheck_tool>
          ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck.js ${PAMPC_NPM_PREFIX}
          ${PROJECT_SOURCE_DIR}/hal/linux/mavlink/pampc.xml ${CMAKE_CURRENT_BINARY_DIR}/crosscheck)
set_tests_properties(MavlinkCrosscheck.AgainstNodeMavlink PROPERTIES FIXTURES_REQUIRED mavlink_npm TIMEOUT 120)

# End-to-end loopback (FlightApp + PAMPC controller on the linux HAL loop <-> fake estimator /
# flight controller process over UDP). Needs the control helper's controller and the hal
# helper's loop; built only when they exist.
if(TARGET pampc_hal_linux AND EXISTS ${PROJECT_SOURCE_DIR}/firmware/app/flight_app_types.hpp AND
   EXISTS ${PROJECT_SOURCE_DIR}/firmware/control/pampc_controller.hpp)
  add_executable(mavlink_fake_vehicle fake_vehicle.cpp)
  target_link_libraries(mavlink_fake_vehicle PRIVATE pampc_mavlink)
  add_executable(mavlink_loopback_test loopback_test.cpp)
  target_link_libraries(mavlink_loopback_test PRIVATE pampc_mavlink pampc_firmware pampc_hal_linux GTest::gtest_main)
  # The flood test's client and one of the operator flights' ground stations are node-mavlink
  # (tests/mavlink/flood.js, gcs_script.js), from the npm fixture.
  target_compile_definitions(mavlink_loopback_test PRIVATE PAMPC_FAKE_VEHICLE="$<TARGET_FILE:mavlink_fake_vehicle>"
                             PAMPC_FLOOD_JS="${CMAKE_CURRENT_SOURCE_DIR}/flood.js"
                             PAMPC_GCS_JS="${CMAKE_CURRENT_SOURCE_DIR}/gcs_script.js"
                             PAMPC_NPM_PREFIX="${PAMPC_NPM_PREFIX}")
  add_dependencies(mavlink_loopback_test mavlink_fake_vehicle)
  gtest_discover_tests(mavlink_loopback_test DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE FIXTURES_REQUIRED mavlink_npm)
  # Issue 12: the sender's time of validity end to end, against the fake vehicle (our codec) and
  # a node-mavlink sender (timesync_sender.js), both with a clock offset and a latency.
  add_executable(mavlink_time_of_validity_test time_of_validity_test.cpp)
  target_link_libraries(mavlink_time_of_validity_test PRIVATE pampc_mavlink pampc_hal_linux GTest::gtest_main)
  target_compile_definitions(mavlink_time_of_validity_test PRIVATE
                             PAMPC_FAKE_VEHICLE="$<TARGET_FILE:mavlink_fake_vehicle>"
                             PAMPC_TSYNC_JS="${CMAKE_CURRENT_SOURCE_DIR}/timesync_sender.js"
                             PAMPC_NPM_PREFIX="${PAMPC_NPM_PREFIX}")
  add_dependencies(mavlink_time_of_validity_test mavlink_fake_vehicle)
  gtest_discover_tests(mavlink_time_of_validity_test DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE FIXTURES_REQUIRED mavlink_npm)
endif()
