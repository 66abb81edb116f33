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
  # The parameter file reader of pampc-board (board_params.hpp; host code, runs before the loop).
  add_library(pampc_board_params STATIC board_params.cpp)
  target_link_libraries(pampc_board_params PUBLIC pampc_host_rules pampc_hal_interfaces)
  target_compile_definitions(pampc_board_params PUBLIC PAMPC_SCALAR=${PAMPC_SCALAR})
  if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    # GCC's note that the std::vector<double> ABI changed in GCC 7.1 (nothing of ours crosses it)
    target_compile_options(pampc_board_params PRIVATE -Wno-psabi)
  endif()

  add_executable(pampc-board board_main.cpp)
  target_link_libraries(pampc-board PRIVATE pampc_board_params pampc_hal_linux pampc_firmware)
  if(TARGET pampc_mavlink)  # --io mavlink (the default then), see board_main.cpp
    target_link_libraries(pampc-board PRIVATE pampc_mavlink)
    target_compile_definitions(pampc-board PRIVATE PAMPC_BOARD_HAS_MAVLINK=1)
  endif()

  # Board build (cross builds): fully static, so the binary needs no shared library of the
  # board's image (the Debian cross toolchain's glibc 2.36 / libstdc++ of GCC 12 are newer than
  # what board images ship); it then runs on any ARMv7 hard-float Linux kernel >= 3.2.
  # PAMPC_BOARD_STATIC=OFF links dynamically (libc, libm, libstdc++, libgcc_s only).
  if(CMAKE_CROSSCOMPILING)
    option(PAMPC_BOARD_STATIC "Link pampc-board fully static in cross builds" ON)
    if(PAMPC_BOARD_STATIC)
      target_link_options(pampc-board PRIVATE -static)
    endif()
  endif()
  # pampc-board stays unstripped (symbols for gdb / addr2line of a board crash);
  # pampc-board.stripped beside it is what toolchain/deploy pushes.
  if(CMAKE_STRIP)
    add_custom_command(TARGET pampc-board POST_BUILD
      COMMAND ${CMAKE_STRIP} --strip-all -o $<TARGET_FILE:pampc-board>.stripped $<TARGET_FILE:pampc-board>
      COMMENT "pampc-board.stripped (deployed binary)" VERBATIM)
  endif()
endif()
