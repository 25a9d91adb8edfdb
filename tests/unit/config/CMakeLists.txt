focrt_add_gtest(NAME test_config_deployment LABEL unit SOURCES deployment_test.cpp shipped_deployments_test.cpp
                LIBS focrt::config)
target_compile_definitions(test_config_deployment PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# Cross-check of the firmware key list against the firmware's config table (header only, standard headers).
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/app/include/focrt/fw/config.hpp)
  focrt_add_gtest(NAME test_config_firmware_keys LABEL unit SOURCES firmware_keys_test.cpp LIBS focrt::config)
  target_include_directories(test_config_firmware_keys PRIVATE ${PROJECT_SOURCE_DIR}/firmware/app/include)
endif()

focrt_add_gtest(NAME test_config_cyclonedds LABEL unit SOURCES cyclonedds_config_test.cpp)
target_compile_definitions(test_config_cyclonedds PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
