focrt_add_gtest(NAME test_can_unit LABEL unit
  SOURCES bus_contract_test.cpp sim_bus_test.cpp bit_timing_test.cpp candump_test.cpp candump_log2long_test.cpp
  LIBS focrt::can)
