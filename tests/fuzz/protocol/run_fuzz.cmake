# Runs one libFuzzer target on a scratch copy of its seed corpus: -DFUZZER -DCORPUS -DWORK -DRUNS -DMAX_TIME,
# and fails unless it executed at least RUNS inputs (libFuzzer exits 0 when MAX_TIME cuts the run short).
# -max_len=72: CAN-FD payloads are <= 64 bytes; a little above keeps the oversize path covered.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
file(GLOB seeds ${CORPUS}/*)
file(COPY ${seeds} DESTINATION ${WORK})
execute_process(COMMAND ${FUZZER} -runs=${RUNS} -max_total_time=${MAX_TIME} -max_len=72 -print_final_stats=1 ${WORK}
                RESULT_VARIABLE rc ERROR_VARIABLE log)
string(REGEX MATCH "stat::number_of_executed_units: *([0-9]+)" m "${log}")
set(executed ${CMAKE_MATCH_1})
string(REGEX MATCH "stat::average_exec_per_sec: *([0-9]+)" m "${log}")
message(STATUS "${FUZZER}: ${executed} executions, ${CMAKE_MATCH_1} exec/s, exit ${rc}")
if(NOT rc EQUAL 0)
  message("${log}")
  message(FATAL_ERROR "${FUZZER} failed with ${rc}")
endif()
if(NOT executed OR executed LESS ${RUNS})
  message(FATAL_ERROR "${FUZZER} executed only ${executed} of ${RUNS} inputs within ${MAX_TIME} s")
endif()
