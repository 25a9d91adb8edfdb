# focrt-impedance: the joint-space / Cartesian impedance controller (logic in libs/robot).
add_executable(focrt-impedance main.cpp)
target_link_libraries(focrt-impedance PRIVATE focrt::robot focrt::cli focrt::stack_tools focrt::ipc focrt::config focrt::rt)
focrt_app_alloc_guard(focrt-impedance)

# impedance_ports.hpp: the process's topics and queue depths, for the process and the tests.
add_library(focrt_impedance_ports INTERFACE)
add_library(focrt::impedance_ports ALIAS focrt_impedance_ports)
target_include_directories(focrt_impedance_ports INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focrt_impedance_ports INTERFACE focrt::ipc)
