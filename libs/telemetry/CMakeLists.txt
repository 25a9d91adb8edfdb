# libs/telemetry: the DDS side of focrt (Cyclone DDS C API). Host only.
#   focrt_dds_types    the IDL in interfaces/idl compiled by idlc (focrt::msg types + ROS 2 JointState)
#   focrt_telemetry    participant/QoS/typed writer+reader wrappers, shm -> DDS conversions, record file
#                      format, echo / record / plot (alias focrt::telemetry)
find_package(CycloneDDS REQUIRED)

set(FOCRT_IDL_DIR ${PROJECT_SOURCE_DIR}/interfaces/idl)
idlc_generate(TARGET focrt_dds_idl FILES ${FOCRT_IDL_DIR}/focrt_msgs.idl ${FOCRT_IDL_DIR}/ros2_sensor_msgs.idl
              WARNINGS no-implicit-extensibility)

# idlc_generate makes an INTERFACE target whose .c files every consumer would compile again; wrap them in one
# static library so each type descriptor is defined exactly once.
add_library(focrt_dds_types STATIC)
target_link_libraries(focrt_dds_types PRIVATE focrt_dds_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(focrt_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(focrt_dds_types focrt_dds_idl_generate)
add_library(focrt::dds_types ALIAS focrt_dds_types)

focrt_library(telemetry SOURCES
  src/status.cpp
  src/dds_config.cpp
  src/participant.cpp
  src/qos.cpp
  src/topics.cpp
  src/convert.cpp
  src/record_file.cpp
  src/echo.cpp
  src/record.cpp
  src/plot.cpp
  src/bridge.cpp
  src/deployment.cpp
  src/setpoints.cpp
  src/tool_args.cpp)
target_link_libraries(focrt_telemetry PUBLIC focrt_dds_types focrt::interfaces focrt::config focrt::cli)
