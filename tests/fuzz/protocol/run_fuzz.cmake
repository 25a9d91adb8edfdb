# Runs one libFuzzer target on a scratch copy of its seed corpus: -DFUZZER -DCORPUS -DWORK -DRUNS -DMAX_TIME.
# -max_len=72: CAN-FD payloads are <= 64 bytes; a little above keeps the oversize path covered.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
file(GLOB seeds ${CORPUS}/*)
file(COPY ${seeds} DESTINATION ${WORK})
execute_process(COMMAND ${FUZZER} -runs=${RUNS} -max_total_time=${MAX_TIME} -max_len=72 -print_final_stats=1 ${WORK}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed with ${rc}")
endif()
