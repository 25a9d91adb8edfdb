# The stack benchmark (sim_quadruped.yaml at 1 kHz vs a bare iceoryx three-hop chain).
if(TARGET focrt-motor-sim AND TARGET focrt-can-transport)
  focrt_add_bench(NAME bench_stack SOURCES stack_bench.cpp LIBS focrt::stack_tools focrt::ipc)
  target_link_libraries(bench_stack PRIVATE focrt::can_transport_ports focrt::impedance_ports
                        focrt::supervisor_ports)
  target_compile_definitions(bench_stack PRIVATE FOCRT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                             FOCRT_CLI="$<TARGET_FILE:focrt>")
  add_dependencies(bench_stack focrt focrt-supervisor focrt-impedance focrt-motor-sim focrt-can-transport)
endif()
