focrt_add_gtest(NAME test_telemetry_convert LABEL unit
  SOURCES test_convert.cpp
  LIBS focrt::telemetry focrt::alloc_guard)
focrt_add_gtest(NAME test_telemetry_record_file LABEL unit
  SOURCES test_record_file.cpp
  LIBS focrt::telemetry)
focrt_add_gtest(NAME test_telemetry_qos LABEL unit TIMEOUT 60
  SOURCES test_qos.cpp
  LIBS focrt::telemetry)
focrt_add_gtest(NAME test_telemetry_bridge LABEL unit TIMEOUT 60
  SOURCES test_bridge.cpp
  LIBS focrt::telemetry)
focrt_add_gtest(NAME test_telemetry_deployment LABEL unit
  SOURCES test_deployment.cpp
  LIBS focrt::telemetry)
target_compile_definitions(test_telemetry_deployment PRIVATE FOCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
focrt_add_gtest(NAME test_telemetry_setpoint_input LABEL unit
  SOURCES test_setpoints.cpp
  LIBS focrt::telemetry focrt::alloc_guard)
focrt_add_gtest(NAME test_telemetry_tool_args LABEL unit
  SOURCES test_tool_args.cpp
  LIBS focrt::telemetry)
