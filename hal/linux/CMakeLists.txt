# The linux board HAL: real-time loop runner, privileges, clock, signals, log drain.
# (hal/linux/mavlink* is reserved for the board I/O of issue 6.)
find_package(Threads REQUIRED)
add_library(pampc_hal_linux STATIC
  monotonic_clock.cpp
  rt_privileges.cpp
  rt_loop.cpp
  stop_signal.cpp)
target_link_libraries(pampc_hal_linux PUBLIC pampc_host_rules pampc_hal_interfaces Threads::Threads)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mavlink/CMakeLists.txt)
  add_subdirectory(mavlink)
endif()

# The board executable needs the control helper's controllers; it is added once they exist.
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/control/pampc_controller.hpp AND
   EXISTS ${PROJECT_SOURCE_DIR}/firmware/control/body_rate_controller.hpp AND
   EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/board_main.cpp)
  add_executable(pampc-board board_main.cpp)
  target_link_libraries(pampc-board PRIVATE pampc_hal_linux pampc_firmware)
  if(TARGET pampc_mavlink)  # --io mavlink (the default then), see board_main.cpp
    target_link_libraries(pampc-board PRIVATE pampc_mavlink)
    target_compile_definitions(pampc-board PRIVATE PAMPC_BOARD_HAS_MAVLINK=1)
  endif()
endif()
