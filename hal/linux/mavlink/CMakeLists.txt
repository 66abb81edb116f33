# MAVLink v2 board I/O (codec, PX4 adapter, UDP link). Built with the firmware rules: it runs on
# the board's control loop (no heap, no exceptions), but it is HAL code (sockets), so it is a
# library of its own, not part of pampc_firmware.
add_library(pampc_mavlink STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/messages.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/px4_adapter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/socket_rx_time.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/udp_board_io.cpp)
target_link_libraries(pampc_mavlink PUBLIC pampc_firmware_rules)
if(TARGET pampc_hal_interfaces)
  target_link_libraries(pampc_mavlink PUBLIC pampc_hal_interfaces)
endif()
