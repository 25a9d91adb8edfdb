# focrt_add_fuzz(NAME target SOURCES ... LIBS ... CORPUS dir RUNS n MAX_TIME s [COMPILE_OPTIONS ...])
# Builds a libFuzzer target and a CTest case (label fuzz) that runs it for a bounded number of executions
# on a fresh copy of the committed seed corpus, so the run never writes into the source tree; the case
# fails unless all RUNS executions happened within MAX_TIME (run_fuzz.cmake).
# Include this file from any tests/fuzz/<area>/CMakeLists.txt (include_guard makes that safe).
include_guard(GLOBAL)

function(focrt_add_fuzz)
  cmake_parse_arguments(F "" "NAME;CORPUS;RUNS;MAX_TIME" "SOURCES;LIBS;COMPILE_OPTIONS" ${ARGN})
  add_executable(${F_NAME} ${F_SOURCES})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS})
  target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer ${F_COMPILE_OPTIONS})
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}_corpus)
  add_test(NAME ${F_NAME}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${F_NAME}> -DCORPUS=${F_CORPUS} -DWORK=${work}
                   -DRUNS=${F_RUNS} -DMAX_TIME=${F_MAX_TIME} -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/run_fuzz.cmake)
  math(EXPR timeout "${F_MAX_TIME} + 60")
  set_tests_properties(${F_NAME} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()
