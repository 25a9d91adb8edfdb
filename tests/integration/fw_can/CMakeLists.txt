focrt_add_gtest(NAME test_fw_can_e2e LABEL integration SOURCES e2e_test.cpp LIBS focrt::fw_can_host TIMEOUT 300)
focrt_add_gtest(NAME test_fw_can_two_process LABEL integration SOURCES two_process_test.cpp
                LIBS focrt::fw_can_host TIMEOUT 300)
target_compile_definitions(test_fw_can_two_process PRIVATE FOCRT_FW_SIM="$<TARGET_FILE:focrt-fw-sim>")
add_dependencies(test_fw_can_two_process focrt-fw-sim)
focrt_add_gtest(NAME test_fw_sim_replay LABEL integration SOURCES replay_test.cpp LIBS focrt::fw_can_host TIMEOUT 120)
target_compile_definitions(test_fw_sim_replay PRIVATE FOCRT_FW_SIM="$<TARGET_FILE:focrt-fw-sim>"
                           FOCRT_REPLAY_DIR="${CMAKE_CURRENT_SOURCE_DIR}/replay")
add_dependencies(test_fw_sim_replay focrt-fw-sim)
# A client written from the published fdcanusb protocol opens focrt-fw-sim --pty as it would a USB fdcanusb.
find_program(FOCRT_PYTHON3 python3 REQUIRED)
add_test(NAME fw_sim_fdcanusb_pty
         COMMAND ${FOCRT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fdcanusb_pty_client.py $<TARGET_FILE:focrt-fw-sim>)
set_tests_properties(fw_sim_fdcanusb_pty PROPERTIES LABELS integration TIMEOUT 120)
