# focrt-supervisor: safety and the only source of MotorCommands (logic in libs/robot).
focrt_add_rt_app(focrt-supervisor SOURCES main.cpp LIBS focrt::robot)
focrt_add_ports_library(supervisor)
