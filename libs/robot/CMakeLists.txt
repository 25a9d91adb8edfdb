# libs/robot: the host-side robot control behind focrt-impedance and focrt-supervisor: two-link leg
# kinematics and gravity, joint-space and Cartesian impedance controllers, the supervisor's state machine and
# command vetting, the foot-tracking tolerance. Eigen fixed-size only. (The launcher, probe, loop reporting
# and the command-line parser are libs/stack_tools and libs/cli.)
find_package(Eigen3 REQUIRED NO_MODULE)
focrt_library(robot SOURCES
  src/config_push.cpp
  src/impedance.cpp
  src/supervisor.cpp
  src/tracking.cpp)
# supervisor.hpp includes libs/foc's thermal model; the firmware's config schema comes with focrt::config.
target_link_libraries(focrt_robot PUBLIC Eigen3::Eigen focrt::config focrt::interfaces focrt::rt focrt::ipc
                      focrt::foc)

# The RT apps count their loop's heap allocations after activation and report them at exit (the integration
# tests assert zero). The counting allocator (rt/ focrt_alloc_guard) replaces malloc; packagers who do not
# want it in a shipped binary configure with -DFOCRT_APP_ALLOC_GUARD=OFF (the exit line then says -1).
option(FOCRT_APP_ALLOC_GUARD "Link the counting allocation guard into the RT apps" ON)
function(focrt_app_alloc_guard target)
  if(FOCRT_APP_ALLOC_GUARD)
    target_link_libraries(${target} PRIVATE focrt::alloc_guard)
    target_compile_definitions(${target} PRIVATE FOCRT_APP_ALLOC_GUARD=1)
  else()
    target_compile_definitions(${target} PRIVATE FOCRT_APP_ALLOC_GUARD=0)
  endif()
endfunction()
