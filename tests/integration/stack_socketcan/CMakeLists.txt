# The whole host stack over SocketCAN inside the QEMU vcan kernel: config/quadruped_socketcan.yaml (with the
# test-only changes run_stack_socketcan.sh lists) under `focrt launch` on can0..can3, against twelve
# simulated controllers (focrt-fw-sim --can) on the same interfaces; tracking checked by
# stack_socketcan_check, the firmware watchdogs by can-utils after a SIGKILL of the transport (guest.sh).
if(TARGET focrt AND TARGET focrt-fw-sim AND TARGET focrt-can-transport AND TARGET focrt-supervisor
   AND TARGET focrt-impedance)
  add_executable(stack_socketcan_check stack_socketcan_check.cpp)
  target_link_libraries(stack_socketcan_check PRIVATE focrt::cli focrt::config focrt::ipc focrt::rt
                        focrt::can_transport_ports focrt::supervisor_ports)

  # Shares the Debian kernel and modules the SocketCAN QEMU test caches.
  add_test(NAME stack_socketcan_qemu
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_stack_socketcan.sh
                   --runner ${PROJECT_SOURCE_DIR}/tests/integration/can/qemu/run_socketcan_qemu.sh
                   --cache ${CMAKE_BINARY_DIR}/qemu-kernel
                   --deployment ${PROJECT_SOURCE_DIR}/config/quadruped_socketcan.yaml
                   --roudi-config ${PROJECT_SOURCE_DIR}/config/roudi.toml
                   --include $<TARGET_FILE:focrt> --include $<TARGET_FILE:focrt-fw-sim>
                   --include $<TARGET_FILE:focrt-can-transport> --include $<TARGET_FILE:focrt-supervisor>
                   --include $<TARGET_FILE:focrt-impedance> --include $<TARGET_FILE:stack_socketcan_check>)
  set_tests_properties(stack_socketcan_qemu PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 400)
endif()
