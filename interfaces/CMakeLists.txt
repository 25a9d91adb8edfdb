# interfaces/: the shared-memory message types exchanged by the host processes (header-only).
add_library(focrt_interfaces INTERFACE)
add_library(focrt::interfaces ALIAS focrt_interfaces)
target_include_directories(focrt_interfaces INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(focrt_interfaces INTERFACE focrt::protocol)
target_compile_features(focrt_interfaces INTERFACE cxx_std_20)
