# pampc-timing (host and cross): wall-clock statistics of the SQP-RTI tick, see pampc_timing.cpp.
find_package(Threads REQUIRED)
add_executable(pampc-timing pampc_timing.cpp)
target_link_libraries(pampc-timing PRIVATE pampc_firmware pampc_host_rules Threads::Threads)
target_compile_definitions(pampc-timing PRIVATE PAMPC_STRINGIFY_SCALAR="${PAMPC_SCALAR}")
