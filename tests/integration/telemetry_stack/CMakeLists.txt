# The whole stack: focrt launch of sim_quadruped.yaml with telemetry, DDS
# subscribers in other processes, the RT processes observed over shared memory. RUN_SERIAL: one RouDi per
# host, and the tests time 1 kHz loops.
if(TARGET focrt-telemetry AND TARGET focrt-can-transport AND TARGET focrt-motor-sim)
  add_executable(dds_motor_states_reader dds_motor_states_reader.cpp)
  target_link_libraries(dds_motor_states_reader PRIVATE focrt::cli focrt::telemetry focrt::test_support)

  focrt_add_gtest(NAME test_telemetry_stack LABEL integration RUN_SERIAL TIMEOUT 90
    SOURCES telemetry_stack_test.cpp
    LIBS focrt::stack_tools focrt::ipc focrt::test_support)
  target_link_libraries(test_telemetry_stack PRIVATE focrt::can_transport_ports focrt::supervisor_ports
                        focrt::impedance_ports focrt::motor_sim_ports)
  target_compile_definitions(test_telemetry_stack PRIVATE
    FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    FOCRT_CLI="$<TARGET_FILE:focrt>"
    FOCRT_APPS_DIR="${PROJECT_BINARY_DIR}/apps"
    DDS_READER="$<TARGET_FILE:dds_motor_states_reader>")
  add_dependencies(test_telemetry_stack dds_motor_states_reader focrt focrt-supervisor focrt-impedance
                   focrt-motor-sim focrt-can-transport focrt-telemetry)
endif()

# Joint units converted once: one `focrt launch --demo` of sim_leg.yaml with the knee reversed and geared,
# every consumer (DDS rt/joint_states, focrt echo / record / status, the status line, the demo's verdict)
# against the simulator's truth.
if(TARGET focrt-telemetry AND TARGET focrt-can-transport AND TARGET focrt-motor-sim)
  focrt_add_gtest(NAME test_joint_units_stack LABEL integration RUN_SERIAL TIMEOUT 90
    SOURCES joint_units_stack_test.cpp
    LIBS focrt::stack_tools focrt::ipc focrt::telemetry focrt::motor focrt::test_support)
  target_link_libraries(test_joint_units_stack PRIVATE focrt::sim focrt::supervisor_ports focrt::motor_sim_ports)
  target_compile_definitions(test_joint_units_stack PRIVATE
    FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    FOCRT_CLI="$<TARGET_FILE:focrt>"
    FOCRT_APPS_DIR="${PROJECT_BINARY_DIR}/apps")
  add_dependencies(test_joint_units_stack focrt focrt-supervisor focrt-impedance focrt-motor-sim
                   focrt-can-transport focrt-telemetry)
endif()
