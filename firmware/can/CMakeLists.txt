# firmware/can: the firmware's CAN side — the moteus register map over the servo, the diagnostic console on
# the tunnel, the simulated configuration flash. Header-only and freestanding (main loop code of the MCU).
add_library(focrt_fw_can INTERFACE)
add_library(focrt::fw_can ALIAS focrt_fw_can)
target_include_directories(focrt_fw_can INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(focrt_fw_can INTERFACE focrt::fw_app focrt::protocol)
target_compile_features(focrt_fw_can INTERFACE cxx_std_20)
focrt_freestanding(focrt_fw_can)

# Host side (SimulatedController, frame text formats for focrt-fw-sim): not freestanding, host builds only.
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(host)
endif()
