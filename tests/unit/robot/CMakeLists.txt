focrt_add_gtest(NAME test_robot LABEL unit
                SOURCES leg_test.cpp impedance_test.cpp supervisor_test.cpp setpoint_test.cpp config_pusher_test.cpp launcher_test.cpp
                LIBS focrt::robot)
target_compile_definitions(test_robot PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
focrt_add_gtest(NAME test_app_options LABEL unit SOURCES app_options_test.cpp LIBS focrt::robot)
