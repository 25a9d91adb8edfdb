# focrt_sim_harness: the closed-loop current-control simulation (libs/foc controller on the libs/motor
# plant) shared by the sim tests and apps/focrt-demo. Host-only, header-only. Guarded because the demo adds
# this folder itself when the sim test layer is not configured.
if(TARGET focrt_sim_harness)
  return()
endif()
add_library(focrt_sim_harness INTERFACE)
add_library(focrt::sim_harness ALIAS focrt_sim_harness)
target_include_directories(focrt_sim_harness INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(focrt_sim_harness INTERFACE focrt::foc focrt::motor)
target_compile_features(focrt_sim_harness INTERFACE cxx_std_20)
