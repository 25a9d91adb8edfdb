# focrt-impedance: the joint-space / Cartesian impedance controller (logic in libs/robot).
focrt_add_rt_app(focrt-impedance SOURCES main.cpp LIBS focrt::robot)
focrt_add_ports_library(impedance)
