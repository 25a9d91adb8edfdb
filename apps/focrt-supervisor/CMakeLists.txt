# focrt-supervisor: safety and the only source of MotorCommands (logic in libs/robot).
add_executable(focrt-supervisor main.cpp)
target_link_libraries(focrt-supervisor PRIVATE focrt::robot focrt::ipc focrt::config focrt::rt)
focrt_app_alloc_guard(focrt-supervisor)
