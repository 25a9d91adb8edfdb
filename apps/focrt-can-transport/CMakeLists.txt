# focrt-can-transport: owns the CAN buses, runs the robot cycle (libs/transport), publishes MotorStates.
add_executable(focrt-can-transport main.cpp)
target_link_libraries(focrt-can-transport PRIVATE focrt::transport focrt::ipc focrt::config focrt::rt)
target_link_libraries(focrt-can-transport PRIVATE focrt::cli focrt::stack_tools)  # options, loop_report.hpp
focrt_app_alloc_guard(focrt-can-transport)

# can_transport_ports.hpp: the process's topics and queue depths, for the process and the tests.
add_library(focrt_can_transport_ports INTERFACE)
add_library(focrt::can_transport_ports ALIAS focrt_can_transport_ports)
target_include_directories(focrt_can_transport_ports INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focrt_can_transport_ports INTERFACE focrt::ipc)
