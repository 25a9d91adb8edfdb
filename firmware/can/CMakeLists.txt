# firmware/can: the firmware's CAN side — the moteus register map over the servo, the diagnostic console on
# the tunnel, the simulated configuration flash. Header-only and freestanding (main loop code of the MCU).
focrt_library(fw_can FREESTANDING)
target_link_libraries(focrt_fw_can INTERFACE focrt::fw_app focrt::protocol)

# Host side (SimulatedController, frame text formats for focrt-fw-sim): not freestanding, host builds only.
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(host)
endif()
