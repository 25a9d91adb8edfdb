# Multi-process tests of the real binaries on a private RouDi (one RouDi per host: RUN_SERIAL).
if(TARGET focrt-motor-sim AND TARGET focrt-can-transport)
  focrt_add_gtest(NAME test_stack LABEL integration RUN_SERIAL TIMEOUT 120 SOURCES stack_test.cpp
                  LIBS focrt::stack_tools focrt::ipc focrt::can focrt::test_support)
  target_link_libraries(test_stack PRIVATE focrt::protocol focrt::sim focrt::can_transport_ports
                        focrt::supervisor_ports focrt::motor_sim_ports)
  target_compile_definitions(test_stack PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                             FOCRT_CLI="$<TARGET_FILE:focrt>" FOCRT_APPS_DIR="${PROJECT_BINARY_DIR}/apps"
                             FOCRT_IPC_PEER="$<TARGET_FILE:focrt_ipc_peer>")
  add_dependencies(test_stack focrt focrt-supervisor focrt-impedance focrt-motor-sim focrt-can-transport
                   focrt_ipc_peer)
endif()
