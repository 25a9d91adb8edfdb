# libs/protocol: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
add_library(focrt_protocol INTERFACE)
add_library(focrt::protocol ALIAS focrt_protocol)
target_include_directories(focrt_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_protocol INTERFACE cxx_std_20)
focrt_freestanding(focrt_protocol)
