focrt_add_gtest(NAME test_control LABEL unit SOURCES trajectory_test.cpp position_law_test.cpp
                velocity_pi_test.cpp encoder_pll_test.cpp peak_current_limiter_test.cpp
                position_loop_test.cpp LIBS focrt::control)
