focrt_add_gtest(NAME test_protocol LABEL unit
  SOURCES varuint_test.cpp can_id_test.cpp scaling_test.cpp parser_test.cpp writer_test.cpp
          moteus_examples_test.cpp server_test.cpp client_test.cpp stream_flow_test.cpp mode_name_test.cpp
  LIBS focrt::protocol)
