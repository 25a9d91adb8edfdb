# libs/control: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
add_library(focrt_control INTERFACE)
add_library(focrt::control ALIAS focrt_control)
target_include_directories(focrt_control INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_control INTERFACE cxx_std_20)
focrt_freestanding(focrt_control)
