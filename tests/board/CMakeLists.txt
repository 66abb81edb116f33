# Board suite (issue 6, the board build):
#  - board_tick_stack_tests: worst-case stack of the app's control tick by stack painting, in
#    every build (native, and cross-built under qemu-arm / qemu-aarch64);
#  - board_workspace_sizes: sizeof of the controller workspace for the target (run by the report);
#  - host: the parameter file reader (board_params_tests) and pampc-board --check-params on the
#    deployed example file;
#  - armhf: BoardReport.* runs toolchain/board-report.sh on the cross-built pampc-board (size,
#    NEEDED, workspace, stack), and shows each of its checks failing on a bad input.
find_package(Threads REQUIRED)
add_executable(board_tick_stack_tests tick_stack_test.cpp)
target_link_libraries(board_tick_stack_tests PRIVATE pampc_firmware Threads::Threads GTest::gtest_main)
gtest_discover_tests(board_tick_stack_tests DISCOVERY_MODE PRE_TEST)

add_executable(board_workspace_sizes workspace_sizes.cpp)
target_link_libraries(board_workspace_sizes PRIVATE pampc_firmware)

if(NOT CMAKE_CROSSCOMPILING)
  if(TARGET pampc_board_params)
    add_executable(board_params_tests board_params_test.cpp)
    target_link_libraries(board_params_tests PRIVATE pampc_board_params GTest::gtest_main)
    target_compile_definitions(board_params_tests PRIVATE
      PAMPC_EXAMPLE_PARAMS="${PROJECT_SOURCE_DIR}/toolchain/board/pampc.conf")
    gtest_discover_tests(board_params_tests DISCOVERY_MODE PRE_TEST)
  endif()
  if(TARGET pampc-board)
    add_test(NAME PampcBoard.AcceptsTheDeployedParameterFileAndRefusesABadOne
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/board_params_cli.sh $<TARGET_FILE:pampc-board>
                     ${PROJECT_SOURCE_DIR}/toolchain/board/pampc.conf)
  endif()
  # Closed loop over MAVLink/UDP against the mavlink suite's fake vehicle (a target of
  # tests/mavlink, resolved at generate time; that suite is added after this one).
  if(TARGET pampc-board AND TARGET pampc_mavlink AND EXISTS ${PROJECT_SOURCE_DIR}/tests/mavlink/fake_vehicle.cpp
     AND (NOT PAMPC_TEST_SUITES OR "mavlink" IN_LIST PAMPC_TEST_SUITES))
    add_test(NAME PampcBoard.FliesToTheParameterFilesHoverSetpointWithItsPx4HoverThrust
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/board_flies_params.sh $<TARGET_FILE:pampc-board>
                     $<TARGET_FILE:mavlink_fake_vehicle>)
    set_tests_properties(PampcBoard.FliesToTheParameterFilesHoverSetpointWithItsPx4HoverThrust
                         PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE)
    # It flies in real time at 100 Hz. The sanitized controller overran its period on 457 of
    # 600 ticks (up to 36 ms a tick), fell back to hover-hold and the vehicle fell (CI at
    # 59cfc9a). Under ASan/UBSan the board's code paths are the fuzz targets' and the udp
    # suite's; the flight is the release builds' test.
    # The binary with its operator modes, a node-mavlink ground station (the mavlink suite's npm
    # fixture) and the fake vehicle playing PX4's modes: 29 s of real time.
    add_test(NAME PampcBoard.OperatorModesFlyANodeMavlinkGroundStationsScript
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/board_operator_node.sh $<TARGET_FILE:pampc-board>
                     $<TARGET_FILE:mavlink_fake_vehicle> ${PROJECT_SOURCE_DIR}/tests/mavlink/gcs_script.js
                     ${CMAKE_BINARY_DIR}/npm)
    set_tests_properties(PampcBoard.OperatorModesFlyANodeMavlinkGroundStationsScript
                         PROPERTIES TIMEOUT 90 RUN_SERIAL TRUE FIXTURES_REQUIRED mavlink_npm)
    if(PAMPC_SANITIZE)
      set_tests_properties(PampcBoard.FliesToTheParameterFilesHoverSetpointWithItsPx4HoverThrust
                                   PampcBoard.OperatorModesFlyANodeMavlinkGroundStationsScript
                           PROPERTIES DISABLED TRUE)
    endif()
  endif()
  return()
endif()

# ---- the board report: armhf cross build only ------------------------------------------------
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" OR NOT TARGET pampc-board)
  return()
endif()
string(REGEX REPLACE "nm$" "size" _size "${CMAKE_NM}")
set(_report ${PROJECT_SOURCE_DIR}/toolchain/board-report.sh)
set(_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
string(REPLACE ";" " " _emulator "${_emulator}")
set(_args
  --binary $<TARGET_FILE:pampc-board> --stripped $<TARGET_FILE:pampc-board>.stripped
  --size ${_size} --readelf ${CMAKE_READELF} --nm ${CMAKE_NM}
  --emulator "${_emulator}"
  --workspace-program $<TARGET_FILE:board_workspace_sizes>
  --stack-test $<TARGET_FILE:board_tick_stack_tests>
  --callgraph-dir ${CMAKE_BINARY_DIR})
add_test(NAME BoardReport.ArmhfBoardBinarySizeLibrariesWorkspaceAndTickStack
         COMMAND bash ${_report} ${_args} --out ${CMAKE_BINARY_DIR}/board-report.txt)
# Each check can fail: the same report with one bad input must fail for that reason
# (--expect-fail CHECK exits 0 only when exactly that check failed).
add_test(NAME BoardReport.FailsOnAMissingBinary
         COMMAND bash ${_report} ${_args} --binary ${CMAKE_CURRENT_BINARY_DIR}/no-such-binary
                 --expect-fail binary)
add_library(board_fixture_shared SHARED fixtures/forbidden_shared.cpp)
add_executable(board_fixture_needs_shared fixtures/needs_shared_main.cpp)
target_link_libraries(board_fixture_needs_shared PRIVATE board_fixture_shared)
add_test(NAME BoardReport.FailsOnAForbiddenNeededLibrary
         COMMAND bash ${_report} ${_args} --binary $<TARGET_FILE:board_fixture_needs_shared>
                 --stripped $<TARGET_FILE:board_fixture_needs_shared> --expect-fail needed)
add_test(NAME BoardReport.FailsOnATickStackAboveBudget
         COMMAND bash ${_report} ${_args} --stack-budget 1024 --expect-fail stack)
set_tests_properties(BoardReport.ArmhfBoardBinarySizeLibrariesWorkspaceAndTickStack
  BoardReport.FailsOnAMissingBinary BoardReport.FailsOnAForbiddenNeededLibrary
  BoardReport.FailsOnATickStackAboveBudget PROPERTIES TIMEOUT 600 LABELS "board")
