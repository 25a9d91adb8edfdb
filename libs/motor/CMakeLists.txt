# libs/motor: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
add_library(focrt_motor INTERFACE)
add_library(focrt::motor ALIAS focrt_motor)
target_include_directories(focrt_motor INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_motor INTERFACE cxx_std_20)
# The motor constants (Kt, KV, flux linkage) are libs/foc's.
target_link_libraries(focrt_motor INTERFACE focrt::foc)
focrt_freestanding(focrt_motor)
