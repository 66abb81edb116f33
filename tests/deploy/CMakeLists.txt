# toolchain/deploy: the dry run prints the right commands for adb and ssh and runs none; a
# missing binary is a clear error with a non-zero exit. Host only (a shell script).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
foreach(case SshDryRunPrintsEveryCommandAndRunsNone AdbDryRunPrintsEveryCommandAndRunsNone
             DefaultsPushTheStrippedBinaryAndTheBoardParameterFile
             MissingBinaryIsAClearErrorWithNonZeroExit BadArgumentsAreRefused)
  add_test(NAME DeployScript.${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh ${case} ${PROJECT_SOURCE_DIR}/toolchain/deploy)
  set_tests_properties(DeployScript.${case} PROPERTIES TIMEOUT 30)
endforeach()
