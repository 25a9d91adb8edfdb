# focrt_add_rt_app(<name> SOURCES <files> LIBS <targets>): an RT process; its main runs the loop
# scaffolding of stack_tools/rt_app.hpp (options, ports, activation, LoopStats, exit line) and, with
# FOCRT_APP_ALLOC_GUARD, counts its loop's allocations (focrt_app_alloc_guard).
function(focrt_add_rt_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} focrt::stack_tools focrt::cli focrt::ipc focrt::config
                        focrt::rt)
  focrt_app_alloc_guard(${name})
endfunction()

# focrt_add_ports_library(<stem> [LIBS <targets>]): <stem>_ports.hpp of the calling folder (a process's
# topics and queue depths) as the INTERFACE target focrt::<stem>_ports, for the process and the tests.
function(focrt_add_ports_library stem)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_library(focrt_${stem}_ports INTERFACE)
  add_library(focrt::${stem}_ports ALIAS focrt_${stem}_ports)
  target_include_directories(focrt_${stem}_ports INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(focrt_${stem}_ports INTERFACE focrt::ipc ${ARG_LIBS})
endfunction()

# apps/: one folder per process plus the focrt tool, each listed here (a missing one is a configure error).
foreach(dir focrt focrt-can-transport focrt-demo focrt-fw-sim focrt-impedance focrt-motor-sim focrt-supervisor
            focrt-telemetry)
  add_subdirectory(${dir})
endforeach()
