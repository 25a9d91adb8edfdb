# focrt-fw-sim: one simulated controller (SIL firmware + plant + CAN node) driven by frames from a file or
# stdin (candump / cansend / fdcanusb lines), or attached to a SimBus.
add_executable(focrt-fw-sim main.cpp)
target_link_libraries(focrt-fw-sim PRIVATE focrt::fw_can_host)
target_link_libraries(focrt-fw-sim PRIVATE focrt::cli)
