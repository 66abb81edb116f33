target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ocp_instantiations_float.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/ocp_instantiations_double.cpp)
