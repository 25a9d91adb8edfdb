# libs/stack_tools: the host tools around the robot stack, apart from robot control (libs/robot):
#   launch.hpp       focrt launch as an object: start order with readiness, watching, stop, exit code, summary
#   launcher.hpp     which processes a deployment needs, where their binaries are, a process group
#   stack_probe.hpp  watches a running stack from its observer rings (status line, summary, focrt status)
#   status.hpp       focrt status: the live state of a running stack, printed from the probe
#   loop_report.hpp  what every RT process reports about its loop (LoopStats, the exit line)
#   rt_app.hpp       the RT processes' shared scaffolding: stop handlers, runtime, activation, LoopGuard
#                    (watchdog + allocation count), LoopStatsTicker
# The probe's foot-tracking figures and launch's tracking verdict use libs/robot's leg model (privately:
# nothing of Eigen or libs/robot reaches this library's users' compile lines). Not RT, except
# loop_report.hpp's fill_loop_stats.
focrt_library(stack_tools SOURCES
  src/launch.cpp
  src/launcher.cpp
  src/status.cpp
  src/stack_probe.cpp)
target_link_libraries(focrt_stack_tools PUBLIC focrt::cli focrt::config focrt::interfaces focrt::rt focrt::ipc
                      PRIVATE focrt::robot)
