# interfaces/: the shared-memory message types exchanged by the host processes (header-only).
focrt_library(interfaces)
target_link_libraries(focrt_interfaces INTERFACE focrt::protocol)
