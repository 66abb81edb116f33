target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ocp_instantiations.cpp)
