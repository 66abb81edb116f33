# The board's main loop logic (header-only template FlightAppT) and the firmware-rules
# compile check of the HAL interfaces it uses.
target_sources(pampc_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/hal_interfaces_check.cpp)
