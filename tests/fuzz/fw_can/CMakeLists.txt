# libFuzzer over the firmware CAN node: frame decoder + register server + the firmware register map and
# console, on the real SIL servo; traps if a command outside the configured limits reaches the servo.
# Built like tests/fuzz/protocol's target (its fuzz.cmake), but run by run_fuzz_counted.cmake, which also
# fails the test when fewer than RUNS inputs were executed before MAX_TIME (so "1,000,000 executions" is
# checked, not assumed). -O1 as libFuzzer recommends: the servo's ISR and gain design dominate each input.
if(NOT FOCRT_FUZZ)
  return()
endif()
add_executable(fuzz_fw_can fuzz_fw_can.cpp)
target_link_libraries(fuzz_fw_can PRIVATE focrt::fw_can focrt::fw_sil)
target_compile_options(fuzz_fw_can PRIVATE -fsanitize=fuzzer -O1)
target_link_options(fuzz_fw_can PRIVATE -fsanitize=fuzzer)
set(runs 1000000)
set(max_time 600)
add_test(NAME fuzz_fw_can
         COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_fw_can> -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/fuzz_fw_can_corpus -DRUNS=${runs} -DMAX_TIME=${max_time}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_counted.cmake)
math(EXPR timeout "${max_time} + 60")
set_tests_properties(fuzz_fw_can PROPERTIES LABELS fuzz TIMEOUT ${timeout})
