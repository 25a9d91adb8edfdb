focrt_add_gtest(NAME test_fw_sil_control LABEL sim SOURCES control_modes_test.cpp LIBS focrt::fw_sil)
focrt_add_gtest(NAME test_fw_sil_faults LABEL sim SOURCES faults_test.cpp LIBS focrt::fw_sil)
focrt_add_gtest(NAME test_fw_sil_limits LABEL sim SOURCES limits_test.cpp LIBS focrt::fw_sil)
