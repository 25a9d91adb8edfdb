# libs/foc: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
add_library(focrt_foc INTERFACE)
add_library(focrt::foc ALIAS focrt_foc)
target_include_directories(focrt_foc INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_foc INTERFACE cxx_std_20)
focrt_freestanding(focrt_foc)

# Compile check: every template instantiated (float and double) under the project warnings and the
# freestanding flags, on the host and in the Cortex-M4F cross build. Not linked by anything.
add_library(focrt_foc_instantiate STATIC src/instantiate_float.cpp src/instantiate_double.cpp)
target_link_libraries(focrt_foc_instantiate PRIVATE focrt::foc)
focrt_freestanding(focrt_foc_instantiate)
