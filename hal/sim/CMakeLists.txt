# SIL implementation of the HAL interfaces (host only; header-only mailboxes).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_library(pampc_hal_sim INTERFACE)
target_link_libraries(pampc_hal_sim INTERFACE pampc_host_rules)
