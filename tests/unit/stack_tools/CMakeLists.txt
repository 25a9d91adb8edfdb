# fake_child: a stand-in process for the Launch tests (reports READY=1 after a delay, never, or exits).
add_executable(stack_tools_fake_child fake_child.cpp)
target_link_libraries(stack_tools_fake_child PRIVATE focrt::cli focrt::rt)
focrt_add_gtest(NAME test_stack_tools LABEL unit SOURCES launcher_test.cpp launch_test.cpp status_names_test.cpp LIBS focrt::stack_tools)
target_compile_definitions(test_stack_tools PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           FAKE_CHILD="$<TARGET_FILE:stack_tools_fake_child>")
add_dependencies(test_stack_tools stack_tools_fake_child)
