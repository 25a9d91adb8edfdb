# Helpers shared by the multi-process tests (test code only; never linked into a shipped binary).
# include/focrt/test/stack_fixture.hpp is header-only: its users link focrt::stack_tools and focrt::ipc themselves.
add_library(focrt_test_support STATIC src/child_process.cpp)
add_library(focrt::test_support ALIAS focrt_test_support)
target_include_directories(focrt_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_test_support PUBLIC cxx_std_20)
