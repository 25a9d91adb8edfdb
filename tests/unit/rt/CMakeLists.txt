focrt_add_gtest(NAME test_rt_histogram LABEL unit SOURCES latency_histogram_test.cpp
                LIBS focrt::rt focrt::alloc_guard)
focrt_add_gtest(NAME test_rt_loops LABEL unit SOURCES periodic_loop_test.cpp data_loop_test.cpp
                LIBS focrt::rt focrt::alloc_guard)
focrt_add_gtest(NAME test_rt_signals LABEL unit SOURCES stop_signal_test.cpp LIBS focrt::rt)
focrt_add_gtest(NAME test_rt_alloc_guard LABEL unit SOURCES alloc_guard_test.cpp
                LIBS focrt::rt focrt::alloc_guard)
focrt_add_gtest(NAME test_rt_process LABEL unit SOURCES process_setup_test.cpp process_table_test.cpp
                systemd_notify_test.cpp LIBS focrt::rt focrt::alloc_guard)
focrt_add_gtest(NAME test_rt_systemd_units LABEL unit SOURCES systemd_units_test.cpp LIBS focrt::rt)
target_compile_definitions(test_rt_systemd_units PRIVATE
                           FOCRT_SYSTEMD_UNIT_DIR="${PROJECT_SOURCE_DIR}/rt/systemd")
focrt_add_gtest(NAME test_rt_loop_watchdog LABEL unit SOURCES loop_watchdog_test.cpp LIBS focrt::rt)
