target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/qp_instantiations.cpp)
target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sqp_instantiations_float.cpp)
target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sqp_instantiations_double.cpp)
