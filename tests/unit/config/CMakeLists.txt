focrt_add_gtest(NAME test_config_deployment LABEL unit SOURCES deployment_test.cpp shipped_deployments_test.cpp
                LIBS focrt::config)
target_compile_definitions(test_config_deployment PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# The firmware-key table derived from the firmware's own config schema, and the deployment's typed reads.
focrt_add_gtest(NAME test_config_firmware_schema LABEL unit SOURCES firmware_schema_test.cpp LIBS focrt::config)
target_compile_definitions(test_config_firmware_schema PRIVATE FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

focrt_add_gtest(NAME test_config_cyclonedds LABEL unit SOURCES cyclonedds_config_test.cpp)
target_compile_definitions(test_config_cyclonedds PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
