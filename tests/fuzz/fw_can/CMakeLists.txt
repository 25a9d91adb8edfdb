# libFuzzer over the firmware CAN node: frame decoder + register server + the firmware register map and
# console, on the real SIL servo; traps if a command outside the configured limits reaches the servo.
# Built and run as tests/fuzz/protocol's target (its fuzz.cmake: fails unless all 1,000,000 executions
# happened, so the figure is checked, not assumed). -O1 as libFuzzer recommends: the servo's ISR and gain
# design dominate each input.
if(NOT FOCRT_FUZZ)
  return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/../protocol/fuzz.cmake)
focrt_add_fuzz(NAME fuzz_fw_can SOURCES fuzz_fw_can.cpp LIBS focrt::fw_can focrt::fw_sil
               CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus RUNS 1000000 MAX_TIME 600 COMPILE_OPTIONS -O1)
