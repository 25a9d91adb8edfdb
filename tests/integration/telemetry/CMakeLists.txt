# Multi-process DDS tests (loopback Cyclone configuration, domain 50). RUN_SERIAL: they time 1 kHz streams.
find_package(CycloneDDS REQUIRED)

# The stand-in ROS 2 subscribers: plain Cyclone C API, nothing from focrt. Their IDL is generated here from
# the ROS 2 .msg definitions (ros2_msg/, msg_to_dds_idl.cmake), as rosidl names and lays out the DDS types.
#   ros2_joint_state_reader           that IDL with idlc's type information (XTypes type identifiers)
#   ros2_joint_state_reader_typeless  the same without type information (idlc -t): it matches by type name
#                                     alone, as rmw_cyclonedds does
#   ros2_joint_state_reader_nested    control: ros2_joint_state_nested.idl, whose annotations change the
#                                     type identifiers, so it must receive nothing
find_program(FOCRT_IDLC idlc REQUIRED)
set(ros2_msgs ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msg/builtin_interfaces/Time.msg
              ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msg/std_msgs/Header.msg
              ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msg/sensor_msgs/JointState.msg)
set(ros2_from_msg ${CMAKE_CURRENT_BINARY_DIR}/ros2_from_msg.idl)
add_custom_command(OUTPUT ${ros2_from_msg}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ros2_from_msg} "-DMSGS=${ros2_msgs}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_dds_idl.cmake
  DEPENDS ${ros2_msgs} ${CMAKE_CURRENT_SOURCE_DIR}/msg_to_dds_idl.cmake
  COMMENT "ROS 2 .msg -> DDS IDL for the stand-in subscribers" VERBATIM)
function(focrt_ros2_reader name idl)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name}_types)
  add_custom_command(OUTPUT ${dir}/ros2_joint_state.c ${dir}/ros2_joint_state.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${idl} ${dir}/ros2_joint_state.idl
    COMMAND ${FOCRT_IDLC} -x final ${ARGN} -o ${dir} ${dir}/ros2_joint_state.idl
    DEPENDS ${idl} COMMENT "idlc ${ARGN} for ${name}" VERBATIM)
  add_executable(${name} ros2_joint_state_reader.cpp ${dir}/ros2_joint_state.c)
  target_include_directories(${name} PRIVATE ${dir})
  target_link_libraries(${name} PRIVATE CycloneDDS::ddsc)
endfunction()
focrt_ros2_reader(ros2_joint_state_reader ${ros2_from_msg})
focrt_ros2_reader(ros2_joint_state_reader_typeless ${ros2_from_msg} -t)
focrt_ros2_reader(ros2_joint_state_reader_nested ${CMAKE_CURRENT_SOURCE_DIR}/ros2_joint_state_nested.idl)

add_executable(telemetry_subscriber telemetry_subscriber.cpp)
target_link_libraries(telemetry_subscriber PRIVATE focrt::cli focrt::telemetry focrt::test_support)

focrt_add_gtest(NAME test_telemetry_dds LABEL integration RUN_SERIAL TIMEOUT 120
  SOURCES telemetry_dds_test.cpp
  LIBS focrt::telemetry focrt::test_support)
target_compile_definitions(test_telemetry_dds PRIVATE
  FOCRT_TELEMETRY_SUBSCRIBER="$<TARGET_FILE:telemetry_subscriber>"
  FOCRT_ROS2_JOINT_STATE_READER="$<TARGET_FILE:ros2_joint_state_reader>"
  FOCRT_ROS2_JOINT_STATE_READER_TYPELESS="$<TARGET_FILE:ros2_joint_state_reader_typeless>"
  FOCRT_ROS2_JOINT_STATE_READER_NESTED="$<TARGET_FILE:ros2_joint_state_reader_nested>")
add_dependencies(test_telemetry_dds telemetry_subscriber ros2_joint_state_reader ros2_joint_state_reader_typeless
  ros2_joint_state_reader_nested)

# The real focrt-telemetry process between iceoryx (its own RouDi) and DDS.
if(TARGET focrt-telemetry)
  add_executable(shm_motor_states_publisher shm_motor_states_publisher.cpp)
  target_link_libraries(shm_motor_states_publisher PRIVATE focrt::cli focrt::ipc focrt::can_transport_ports
                        focrt::test_support)
  focrt_add_gtest(NAME test_telemetry_process LABEL integration RUN_SERIAL TIMEOUT 120
    SOURCES telemetry_process_test.cpp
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
    SOURCES telemetry_record_plot_test.cpp
    LIBS focrt::telemetry)
  target_compile_definitions(test_telemetry_record_plot PRIVATE FOCRT_RECORD_BINARY="$<TARGET_FILE:focrt-record>")
  add_dependencies(test_telemetry_record_plot focrt-record)
endif()

# Setpoints end to end: focrt launch of sim_leg.yaml (telemetry on, input disabled / enabled) on a private
# RouDi, a DDS setpoint writer in the test, joints and SupervisorStatus read back from shared memory.
if(TARGET focrt-telemetry AND TARGET focrt-motor-sim AND TARGET focrt-can-transport)
  focrt_add_gtest(NAME test_telemetry_setpoints LABEL integration RUN_SERIAL TIMEOUT 120
    SOURCES telemetry_setpoints_test.cpp
    LIBS focrt::telemetry focrt::stack_tools focrt::ipc focrt::test_support)
  target_link_libraries(test_telemetry_setpoints PRIVATE focrt::can_transport_ports focrt::supervisor_ports
                        focrt::telemetry_ports)
  target_compile_definitions(test_telemetry_setpoints PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    FOCRT_CLI="$<TARGET_FILE:focrt>" FOCRT_APPS_DIR="${PROJECT_BINARY_DIR}/apps")
  add_dependencies(test_telemetry_setpoints focrt focrt-supervisor focrt-impedance focrt-motor-sim
    focrt-can-transport focrt-telemetry)
endif()
