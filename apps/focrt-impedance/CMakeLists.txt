# focrt-impedance: the joint-space / Cartesian impedance controller (logic in libs/robot).
add_executable(focrt-impedance main.cpp)
target_link_libraries(focrt-impedance PRIVATE focrt::robot focrt::ipc focrt::config focrt::rt)
focrt_app_alloc_guard(focrt-impedance)
