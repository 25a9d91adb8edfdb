# Multi-process iceoryx tests. Each test that starts RouDi runs alone (RUN_SERIAL): one RouDi per host.
add_executable(focrt_ipc_peer ipc_peer.cpp)
target_link_libraries(focrt_ipc_peer PRIVATE focrt::cli focrt::ipc focrt::test_support)

focrt_add_gtest(NAME test_ipc_roudi LABEL integration RUN_SERIAL TIMEOUT 60
                SOURCES ipc_roudi_test.cpp ipc_support.cpp LIBS focrt::ipc focrt::alloc_guard)
focrt_add_gtest(NAME test_ipc_no_roudi LABEL integration RUN_SERIAL TIMEOUT 60
                SOURCES ipc_no_roudi_test.cpp ipc_support.cpp LIBS focrt::ipc)
focrt_add_gtest(NAME test_ipc_roudi_wedge LABEL integration RUN_SERIAL TIMEOUT 90
                SOURCES ipc_roudi_wedge_test.cpp ipc_support.cpp LIBS focrt::ipc)
foreach(t test_ipc_roudi test_ipc_no_roudi test_ipc_roudi_wedge)
  add_dependencies(${t} focrt_ipc_peer)
  target_compile_definitions(${t} PRIVATE FOCRT_IPC_PEER="$<TARGET_FILE:focrt_ipc_peer>"
                             FOCRT_ROUDI_CONFIG="${PROJECT_SOURCE_DIR}/config/roudi.toml")
endforeach()
