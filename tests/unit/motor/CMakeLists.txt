focrt_add_gtest(NAME test_motor LABEL unit
  SOURCES pmsm_test.cpp inverter_test.cpp sensors_test.cpp plant_test.cpp presets_test.cpp
  LIBS focrt::motor)
