# The firmware library: pure math and control. Sources are added by each sub-folder.
add_library(pampc_firmware STATIC)
target_link_libraries(pampc_firmware PUBLIC pampc_firmware_rules)
target_compile_definitions(pampc_firmware PUBLIC PAMPC_SCALAR=${PAMPC_SCALAR})
foreach(part common model ocp solver control app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
