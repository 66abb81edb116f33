# Build-time checks of the firmware rules live here (symbol check). Populated by the foundation work.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/timing/CMakeLists.txt)
  add_subdirectory(timing)
endif()
