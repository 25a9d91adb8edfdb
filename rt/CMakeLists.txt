# rt/: the real-time runtime of the host processes (scheduling, loops, latency statistics, signals,
# systemd notification, the process table) and the test-only allocation guard.
add_library(focrt_rt STATIC
  src/latency_histogram.cpp
  src/loop_watchdog.cpp
  src/process_setup.cpp
  src/stop_signal.cpp
  src/systemd_notify.cpp)
add_library(focrt::rt ALIAS focrt_rt)
target_include_directories(focrt_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_rt PUBLIC cxx_std_20)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FOCRT_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(focrt_rt PUBLIC focrt::interfaces PRIVATE PkgConfig::FOCRT_SYSTEMD)

# Counting allocator for tests and benchmarks only: it replaces the process's malloc family, so it must
# never be linked into a shipped binary. STATIC so its thread-local counters are initial-exec TLS (a
# dynamic TLS access could itself call malloc).
add_library(focrt_alloc_guard STATIC src/alloc_guard.cpp)
add_library(focrt::alloc_guard ALIAS focrt_alloc_guard)
target_include_directories(focrt_alloc_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_alloc_guard PUBLIC cxx_std_20)
