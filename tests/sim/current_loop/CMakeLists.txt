if(NOT TARGET focrt_sim_harness)
  add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/../harness ${CMAKE_BINARY_DIR}/tests/sim/harness_for_current_loop)
endif()
focrt_add_gtest(NAME test_sim_current_loop LABEL sim TIMEOUT 120
  SOURCES current_loop_sim_test.cpp
  LIBS focrt::sim_harness)
