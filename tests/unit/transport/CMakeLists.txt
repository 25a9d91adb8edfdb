focrt_add_gtest(NAME test_transport LABEL unit TIMEOUT 120
                SOURCES units_test.cpp frames_test.cpp cycle_test.cpp setup_test.cpp
                LIBS focrt::transport focrt::sim focrt::alloc_guard)
target_compile_definitions(test_transport PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
