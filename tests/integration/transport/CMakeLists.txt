# Process-level tests of focrt-can-transport and focrt-motor-sim on SimBus with a private RouDi (RUN_SERIAL).
if(TARGET focrt-can-transport AND TARGET focrt-motor-sim)
  add_executable(transport_probe transport_probe.cpp)
  target_link_libraries(transport_probe PRIVATE focrt::cli focrt::ipc focrt::sim focrt::test_support
                        focrt::can_transport_ports focrt::supervisor_ports focrt::motor_sim_ports)
  focrt_add_gtest(NAME test_transport_process LABEL integration RUN_SERIAL TIMEOUT 120
                  SOURCES transport_process_test.cpp LIBS focrt::ipc focrt::can focrt::test_support)
  target_compile_definitions(test_transport_process PRIVATE
    FOCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FOCRT_TRANSPORT_BINARY="$<TARGET_FILE:focrt-can-transport>"
    FOCRT_MOTOR_SIM_BINARY="$<TARGET_FILE:focrt-motor-sim>"
    FOCRT_TRANSPORT_PROBE="$<TARGET_FILE:transport_probe>")
  add_dependencies(test_transport_process focrt-can-transport focrt-motor-sim transport_probe)
endif()
