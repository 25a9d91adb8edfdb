# focrt-motor-sim: the simulated motor controllers on the deployment's simulated buses (libs/sim).
add_executable(focrt-motor-sim main.cpp)
target_link_libraries(focrt-motor-sim PRIVATE focrt::sim focrt::ipc focrt::config focrt::rt)
target_link_libraries(focrt-motor-sim PRIVATE focrt::robot)  # loop_report.hpp
focrt_app_alloc_guard(focrt-motor-sim)
