focrt_add_gtest(NAME test_config_deployment LABEL unit SOURCES deployment_test.cpp shipped_deployments_test.cpp
                LIBS focrt::config)
target_compile_definitions(test_config_deployment PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
