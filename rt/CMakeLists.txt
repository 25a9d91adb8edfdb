# rt/: the real-time runtime of the host processes (scheduling, loops, latency statistics, signals,
# systemd notification, the process table) and the test-only allocation guard.
focrt_library(rt SOURCES
  src/latency_histogram.cpp
  src/loop_watchdog.cpp
  src/process_setup.cpp
  src/stop_signal.cpp
  src/systemd_notify.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FOCRT_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(focrt_rt PUBLIC focrt::interfaces PRIVATE PkgConfig::FOCRT_SYSTEMD)

# Counting allocator for tests and benchmarks only: it replaces the process's malloc family, so it must
# never be linked into a shipped binary. STATIC so its thread-local counters are initial-exec TLS (a
# dynamic TLS access could itself call malloc).
focrt_library(alloc_guard SOURCES src/alloc_guard.cpp)
