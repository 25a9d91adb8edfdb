focrt_add_gtest(NAME test_ipc_config LABEL unit SOURCES roudi_config_test.cpp LIBS focrt::ipc)
target_compile_definitions(test_ipc_config PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
focrt_add_gtest(NAME test_ipc_observer_ring LABEL unit SOURCES observer_ring_test.cpp
                LIBS focrt::ipc focrt::alloc_guard)
focrt_add_gtest(NAME test_ipc_port_graph LABEL unit SOURCES port_graph_test.cpp
                LIBS focrt::can_transport_ports focrt::supervisor_ports focrt::impedance_ports
                     focrt::motor_sim_ports focrt::telemetry_ports)
target_compile_definitions(test_ipc_port_graph PRIVATE FOCRT_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
                           FOCRT_APPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/apps")
