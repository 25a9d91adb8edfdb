focrt_add_gtest(NAME test_cli LABEL unit SOURCES option_parser_test.cpp LIBS focrt::cli)
