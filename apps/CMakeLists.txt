# apps/: one folder per process plus the focrt tool, each listed here (a missing one is a configure error).
foreach(dir focrt focrt-can-transport focrt-demo focrt-fw-sim focrt-impedance focrt-motor-sim focrt-supervisor
            focrt-telemetry)
  add_subdirectory(${dir})
endforeach()
