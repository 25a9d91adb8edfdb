# Multi-process DDS tests (loopback Cyclone configuration, domain 50). RUN_SERIAL: they time 1 kHz streams.
find_package(CycloneDDS REQUIRED)

# The stand-in ROS 2 subscriber: its own IDL copy, plain Cyclone C API, nothing from focrt.
idlc_generate(TARGET focrt_it_ros2_idl FILES ros2_joint_state.idl WARNINGS no-implicit-extensibility)
add_executable(ros2_joint_state_reader ros2_joint_state_reader.cpp)
target_link_libraries(ros2_joint_state_reader PRIVATE focrt_it_ros2_idl CycloneDDS::ddsc)

add_executable(telemetry_subscriber telemetry_subscriber.cpp)
target_link_libraries(telemetry_subscriber PRIVATE focrt::telemetry)

focrt_add_gtest(NAME test_telemetry_dds LABEL integration RUN_SERIAL TIMEOUT 120
  SOURCES test_telemetry_dds.cpp
  LIBS focrt::telemetry focrt::test_support)
target_compile_definitions(test_telemetry_dds PRIVATE
  FOCRT_TELEMETRY_SUBSCRIBER="$<TARGET_FILE:telemetry_subscriber>"
  FOCRT_ROS2_JOINT_STATE_READER="$<TARGET_FILE:ros2_joint_state_reader>")
add_dependencies(test_telemetry_dds telemetry_subscriber ros2_joint_state_reader)

# The real focrt-telemetry process between iceoryx (its own RouDi) and DDS.
if(TARGET focrt-telemetry)
  add_executable(shm_motor_states_publisher shm_motor_states_publisher.cpp)
  target_link_libraries(shm_motor_states_publisher PRIVATE focrt::ipc)
  focrt_add_gtest(NAME test_telemetry_process LABEL integration RUN_SERIAL TIMEOUT 120
    SOURCES test_telemetry_process.cpp
    LIBS focrt::ipc focrt::test_support)
  target_compile_definitions(test_telemetry_process PRIVATE
    FOCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FOCRT_TELEMETRY_BINARY="$<TARGET_FILE:focrt-telemetry>"
    FOCRT_TELEMETRY_SUBSCRIBER="$<TARGET_FILE:telemetry_subscriber>"
    FOCRT_SHM_PUBLISHER="$<TARGET_FILE:shm_motor_states_publisher>")
  add_dependencies(test_telemetry_process focrt-telemetry telemetry_subscriber shm_motor_states_publisher)
endif()

# focrt record (its own process) then focrt plot.
if(TARGET focrt-record)
  focrt_add_gtest(NAME test_telemetry_record_plot LABEL integration RUN_SERIAL TIMEOUT 120
    SOURCES test_telemetry_record_plot.cpp
    LIBS focrt::telemetry)
  target_compile_definitions(test_telemetry_record_plot PRIVATE FOCRT_RECORD_BINARY="$<TARGET_FILE:focrt-record>")
  add_dependencies(test_telemetry_record_plot focrt-record)
endif()

# Setpoints end to end: focrt launch of sim_leg.yaml (telemetry on, input disabled / enabled) on a private
# RouDi, a DDS setpoint writer in the test, joints and SupervisorStatus read back from shared memory.
if(TARGET focrt-telemetry AND TARGET focrt-motor-sim AND TARGET focrt-can-transport)
  focrt_add_gtest(NAME test_telemetry_setpoints LABEL integration RUN_SERIAL TIMEOUT 120
    SOURCES test_telemetry_setpoints.cpp
    LIBS focrt::telemetry focrt::robot focrt::ipc)
  target_include_directories(test_telemetry_setpoints PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/stack)
  target_compile_definitions(test_telemetry_setpoints PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    FOCRT_CLI="$<TARGET_FILE:focrt>" FOCRT_APPS_DIR="${PROJECT_BINARY_DIR}/apps")
  add_dependencies(test_telemetry_setpoints focrt focrt-supervisor focrt-impedance focrt-motor-sim
    focrt-can-transport focrt-telemetry)
endif()
