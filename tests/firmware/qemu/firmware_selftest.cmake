# Firmware self-test (firmware/targets/mps2_an386/selftest): the image must pass under QEMU, and its
# float32 figures must agree with the host SIL float32 run of the same scenario (tests/sim/firmware).
focrt_add_qemu_test(IMAGE fw_selftest)
add_executable(test_fw_qemu_vs_sil ${PROJECT_SOURCE_DIR}/tests/sim/firmware/qemu_vs_sil_test.cpp)
target_link_libraries(test_fw_qemu_vs_sil PRIVATE focrt::fw_sil GTest::gtest_main)
target_compile_definitions(test_fw_qemu_vs_sil PRIVATE FOCRT_QEMU="${QEMU_SYSTEM_ARM}"
                           FOCRT_FW_SELFTEST_ELF="${FOCRT_M4_BUILD_DIR}/images/fw_selftest.elf")
gtest_discover_tests(test_fw_qemu_vs_sil DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware TIMEOUT 180)
