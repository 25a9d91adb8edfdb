# focrt-telemetry: the shared-memory → DDS bridge process (the stack's only network door).
add_library(focrt_telemetry_app STATIC telemetry_app.cpp)
target_include_directories(focrt_telemetry_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(focrt_telemetry_app PUBLIC focrt::telemetry focrt::ipc focrt::config focrt::rt)

add_executable(focrt-telemetry main.cpp)
target_link_libraries(focrt-telemetry PRIVATE focrt_telemetry_app focrt::cli)
# The network door carries neither robot control nor Eigen: a configure error if anything pulls them in.
include(FocrtLinkCheck)
focrt_forbid_links(TARGET focrt-telemetry FORBIDDEN focrt::robot Eigen3::Eigen)

# Standalone tools; the focrt CLI (apps/focrt) calls the same run_echo / run_record / run_plot.
add_executable(focrt-echo tools_main.cpp)
target_compile_definitions(focrt-echo PRIVATE FOCRT_TOOL_ECHO)
target_link_libraries(focrt-echo PRIVATE focrt::telemetry focrt::rt)
add_executable(focrt-record tools_main.cpp)
target_compile_definitions(focrt-record PRIVATE FOCRT_TOOL_RECORD)
target_link_libraries(focrt-record PRIVATE focrt::telemetry focrt::rt)
add_executable(focrt-plot tools_main.cpp)
target_compile_definitions(focrt-plot PRIVATE FOCRT_TOOL_PLOT)
target_link_libraries(focrt-plot PRIVATE focrt::telemetry focrt::rt)

focrt_add_ports_library(telemetry)
