# focrt-can-transport: owns the CAN buses, runs the robot cycle (libs/transport), publishes MotorStates.
add_executable(focrt-can-transport main.cpp)
target_link_libraries(focrt-can-transport PRIVATE focrt::transport focrt::ipc focrt::config focrt::rt)
target_link_libraries(focrt-can-transport PRIVATE focrt::robot)  # loop_report.hpp
focrt_app_alloc_guard(focrt-can-transport)
