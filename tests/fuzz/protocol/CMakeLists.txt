# libFuzzer over the protocol frame decoder, the register server and the reply parser (clang, preset "fuzz").
if(NOT FOCRT_FUZZ)
  return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz.cmake)
focrt_add_fuzz(NAME fuzz_protocol SOURCES fuzz_protocol.cpp LIBS focrt::protocol
               CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus RUNS 1000000 MAX_TIME 300)
