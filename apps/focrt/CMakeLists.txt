# focrt: the command-line tool (launch, status, echo, record, plot).
add_executable(focrt main.cpp)
target_link_libraries(focrt PRIVATE focrt::stack_tools focrt::cli focrt::robot focrt::ipc focrt::config focrt::rt
                      focrt::telemetry)
