# Control: PAMPC controller, references, fallback law, body-rate loop and mixer.
# Header-only templates; the explicit instantiations (float / double, N_MAX = 40) live in
# control_instantiations.cpp.
target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/control_instantiations.cpp)
