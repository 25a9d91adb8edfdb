focrt_add_gtest(NAME test_telemetry_convert LABEL unit
  SOURCES convert_test.cpp
  LIBS focrt::telemetry focrt::alloc_guard)
focrt_add_gtest(NAME test_telemetry_record_file LABEL unit
  SOURCES record_file_test.cpp
  LIBS focrt::telemetry)
target_compile_definitions(test_telemetry_record_file PRIVATE FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
focrt_add_gtest(NAME test_telemetry_qos LABEL unit TIMEOUT 60
  SOURCES qos_test.cpp
  LIBS focrt::telemetry)
focrt_add_gtest(NAME test_telemetry_bridge LABEL unit TIMEOUT 60
  SOURCES bridge_test.cpp
  LIBS focrt::telemetry)
focrt_add_gtest(NAME test_telemetry_deployment LABEL unit
  SOURCES deployment_test.cpp
  LIBS focrt::telemetry)
target_compile_definitions(test_telemetry_deployment PRIVATE FOCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
focrt_add_gtest(NAME test_telemetry_setpoint_input LABEL unit
  SOURCES setpoints_test.cpp
  LIBS focrt::telemetry focrt::alloc_guard)
focrt_add_gtest(NAME test_telemetry_tool_args LABEL unit
  SOURCES tool_args_test.cpp
  LIBS focrt::telemetry)
