# Tests in layers; every test carries exactly one CTest label:
#   unit        module tests (run under ASan + UBSan in ./dev test)
#   sim         closed-loop tests against the motor plant (simulated time)
#   firmware    firmware images under qemu-system-arm
#   integration multi-process tests of the real binaries
#   fuzz        bounded libFuzzer runs
# Each area lives in its own folder (tests/<layer>/<area>/CMakeLists.txt) and is picked up here.
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
include(GoogleTest)

# focrt_add_gtest(NAME name LABEL label SOURCES ... LIBS ... [TIMEOUT s] [RUN_SERIAL])
function(focrt_add_gtest)
  cmake_parse_arguments(T "RUN_SERIAL" "NAME;LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(props LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT})
  if(T_RUN_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

set(FOCRT_TEST_LAYERS "unit;sim;firmware;integration;fuzz;bench" CACHE STRING "Test layers to configure")
function(focrt_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS})
  set_property(GLOBAL APPEND PROPERTY FOCRT_BENCHES ${B_NAME})
endfunction()

# Helpers the multi-process tests share (focrt::test_support).
add_subdirectory(support)

foreach(layer ${FOCRT_TEST_LAYERS})
  file(GLOB areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*)
  foreach(area ${areas})
    if(IS_DIRECTORY ${area})
      add_subdirectory(${area})  # a folder without a CMakeLists.txt is a configure error
    endif()
  endforeach()
endforeach()

# Benchmarks: ./dev bench runs every program listed in ${CMAKE_BINARY_DIR}/benches.txt, in order.
# focrt_add_bench(NAME name SOURCES ... LIBS ...) builds a Google Benchmark (or measured-harness) program.
get_property(focrt_benches GLOBAL PROPERTY FOCRT_BENCHES)
set(lines "")
foreach(b ${focrt_benches})
  string(APPEND lines "$<TARGET_FILE:${b}>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/benches.txt CONTENT "${lines}")
