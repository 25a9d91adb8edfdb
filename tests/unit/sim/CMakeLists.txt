focrt_add_gtest(NAME test_sim LABEL unit TIMEOUT 120
                SOURCES leg_test.cpp rig_test.cpp runner_test.cpp deployment_test.cpp
                LIBS focrt::sim)
target_compile_definitions(test_sim PRIVATE FOCRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
