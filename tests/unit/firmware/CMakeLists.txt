focrt_add_gtest(NAME test_fw_app LABEL unit
                SOURCES config_test.cpp current_gain_figures_test.cpp double_buffer_test.cpp servo_logic_test.cpp
                LIBS focrt::fw_app)
