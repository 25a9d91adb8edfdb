# focrt-can-transport: owns the CAN buses, runs the robot cycle (libs/transport), publishes MotorStates.
focrt_add_rt_app(focrt-can-transport SOURCES main.cpp LIBS focrt::transport)
focrt_add_ports_library(can_transport)
