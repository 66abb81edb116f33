# Header-only HAL interfaces. Firmware-clean (no heap, no exceptions, no RTTI): firmware/app
# includes them under the firmware rules, which is what proves it (firmware/app/*.cpp).
# Host code links this target to get the include path without the firmware compile flags.
add_library(pampc_hal_interfaces INTERFACE)
target_include_directories(pampc_hal_interfaces INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pampc_hal_interfaces INTERFACE Eigen3::Eigen)
