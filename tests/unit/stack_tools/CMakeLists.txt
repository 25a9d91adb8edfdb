focrt_add_gtest(NAME test_stack_tools LABEL unit SOURCES launcher_test.cpp LIBS focrt::stack_tools)
target_compile_definitions(test_stack_tools PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
