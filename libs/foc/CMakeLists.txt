# libs/foc: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
add_library(focrt_foc INTERFACE)
add_library(focrt::foc ALIAS focrt_foc)
target_include_directories(focrt_foc INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_foc INTERFACE cxx_std_20)
focrt_freestanding(focrt_foc)
