# focrt-demo: closed-loop current-control simulation of one motor (X4114 class) with its step-response
# figures; exit status 0 only if they meet the spec
# (bandwidth within 10 %, overshoot <= 5 %, steady-state error <= 0.5 %). The closed-loop code is the sim tests' harness.
if(NOT TARGET focrt_sim_harness)
  add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/../../tests/sim/harness ${CMAKE_BINARY_DIR}/tests/sim/harness_for_demo)
endif()
add_executable(focrt-demo main.cpp)
target_link_libraries(focrt-demo PRIVATE focrt::sim_harness)
