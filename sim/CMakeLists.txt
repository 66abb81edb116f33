# The Bullet software-in-the-loop rig (host only): physics, camera + landmarks, VIO model,
# scenarios, run log / metrics, and the pampc-sil command line.
find_package(PkgConfig REQUIRED)
# Debian ships a double-precision build of Bullet beside the float one: the SIL uses it.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)

add_library(pampc_sim_core STATIC
  scenario.cpp
  rotor_layout.cpp
  vehicle_world.cpp
  camera_model.cpp
  vio_model.cpp
  mission.cpp
  run_log.cpp)
target_link_libraries(pampc_sim_core PUBLIC pampc_host_rules PkgConfig::BULLET PkgConfig::YAMLCPP)

# The closed loop needs the controller (firmware/control/pampc_controller.hpp).
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/control/pampc_controller.hpp)
  add_library(pampc_sil_runner STATIC sil_runner.cpp sil_runner_clusters.cpp)
  # LINK_ONLY: the firmware's objects without its compile rules (-fno-exceptions, -Werror):
  # this host tool uses exceptions for its error reporting; the firmware code is unchanged.
  target_link_libraries(pampc_sil_runner PUBLIC pampc_sim_core pampc_hal_sim $<LINK_ONLY:pampc_firmware>)
  target_compile_definitions(pampc_sil_runner PUBLIC PAMPC_SCALAR=${PAMPC_SCALAR})
  add_executable(pampc-sil main.cpp)
  target_link_libraries(pampc-sil PRIVATE pampc_sil_runner)
  # The board flies float: the same SIL with the firmware in float (the Bullet world, camera
  # and VIO stay double), whatever PAMPC_SCALAR is.
  add_library(pampc_sil_runner_float STATIC sil_runner.cpp sil_runner_clusters.cpp)
  target_link_libraries(pampc_sil_runner_float PUBLIC pampc_sim_core pampc_hal_sim $<LINK_ONLY:pampc_firmware>)
  target_compile_definitions(pampc_sil_runner_float PUBLIC PAMPC_SCALAR=float)
  add_executable(pampc-sil-float main.cpp)
  target_link_libraries(pampc-sil-float PRIVATE pampc_sil_runner_float)
  set(PAMPC_SIL_CLOSED_LOOP ON CACHE INTERNAL "")
else()
  message(STATUS "pampc-sil: firmware/control/pampc_controller.hpp not there yet, closed loop not built")
  set(PAMPC_SIL_CLOSED_LOOP OFF CACHE INTERNAL "")
endif()
