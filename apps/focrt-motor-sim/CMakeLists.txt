# focrt-motor-sim: the simulated motor controllers on the deployment's simulated buses (libs/sim).
focrt_add_rt_app(focrt-motor-sim SOURCES main.cpp LIBS focrt::sim)
focrt_add_ports_library(motor_sim LIBS focrt::sim)
