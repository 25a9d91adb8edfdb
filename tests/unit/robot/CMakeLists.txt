focrt_add_gtest(NAME test_robot LABEL unit
                SOURCES leg_test.cpp impedance_test.cpp supervisor_test.cpp setpoint_test.cpp config_push_test.cpp
                LIBS focrt::robot)
target_compile_definitions(test_robot PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
