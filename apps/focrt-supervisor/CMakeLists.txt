# focrt-supervisor: safety and the only source of MotorCommands (logic in libs/robot).
add_executable(focrt-supervisor main.cpp)
target_link_libraries(focrt-supervisor PRIVATE focrt::robot focrt::cli focrt::stack_tools focrt::ipc focrt::config focrt::rt)
focrt_app_alloc_guard(focrt-supervisor)

# supervisor_ports.hpp: the process's topics and queue depths, for the process and the tests.
add_library(focrt_supervisor_ports INTERFACE)
add_library(focrt::supervisor_ports ALIAS focrt_supervisor_ports)
target_include_directories(focrt_supervisor_ports INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focrt_supervisor_ports INTERFACE focrt::ipc)
