focrt_add_gtest(
  NAME test_foc
  LABEL unit
  SOURCES transforms_test.cpp
          motor_constants_test.cpp
          fortescue_test.cpp
          power_test.cpp
          svpwm_test.cpp
          pi_test.cpp
          pi_design_test.cpp
          current_loop_test.cpp
          field_weakening_test.cpp
          thermal_test.cpp
          fast_trig_test.cpp
          foc_step_test.cpp
  LIBS focrt::foc focrt::motor)
