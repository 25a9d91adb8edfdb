focrt_add_gtest(NAME test_sim LABEL unit TIMEOUT 120
                SOURCES leg_test.cpp rig_test.cpp runner_test.cpp
                LIBS focrt::sim)
