focrt_add_gtest(NAME test_protocol LABEL unit
  SOURCES test_varuint.cpp test_can_id.cpp test_scaling.cpp test_parser.cpp test_writer.cpp
          test_moteus_examples.cpp test_server.cpp test_client.cpp test_stream_flow.cpp
  LIBS focrt::protocol)
