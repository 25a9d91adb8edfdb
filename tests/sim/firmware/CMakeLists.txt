focrt_add_gtest(NAME test_fw_sil_modes LABEL sim SOURCES modes_test.cpp LIBS focrt::fw_sil)
