# focrt-motor-sim: the simulated motor controllers on the deployment's simulated buses (libs/sim).
add_executable(focrt-motor-sim main.cpp)
target_link_libraries(focrt-motor-sim PRIVATE focrt::sim focrt::ipc focrt::config focrt::rt)
target_link_libraries(focrt-motor-sim PRIVATE focrt::cli focrt::stack_tools)  # options, loop_report.hpp
focrt_app_alloc_guard(focrt-motor-sim)

# motor_sim_ports.hpp: the process's topics and queue depths, for the process and the tests.
add_library(focrt_motor_sim_ports INTERFACE)
add_library(focrt::motor_sim_ports ALIAS focrt_motor_sim_ports)
target_include_directories(focrt_motor_sim_ports INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focrt_motor_sim_ports INTERFACE focrt::ipc focrt::sim)
