# Firmware figures for ./dev bench: SIL speed (host), and the Cortex-M4F image's instructions per ISR step
# (qemu -icount shift=0 + SysTick) and section sizes.
focrt_add_bench(NAME bench_fw_sil_speed SOURCES sil_speed_bench.cpp LIBS focrt::fw_sil)
if(FOCRT_M4_BUILD_DIR)
  find_program(QEMU_SYSTEM_ARM_BENCH qemu-system-arm)
  find_program(ARM_NM arm-none-eabi-nm)
  find_program(ARM_SIZE arm-none-eabi-size)
  find_program(ARM_OBJDUMP arm-none-eabi-objdump)
  find_program(ARM_ADDR2LINE arm-none-eabi-addr2line)
  focrt_add_bench(NAME bench_fw_m4 SOURCES m4_bench.cpp)
  target_compile_definitions(bench_fw_m4 PRIVATE FOCRT_QEMU="${QEMU_SYSTEM_ARM_BENCH}" FOCRT_ARM_NM="${ARM_NM}"
                             FOCRT_ARM_SIZE="${ARM_SIZE}" FOCRT_ARM_OBJDUMP="${ARM_OBJDUMP}"
                             FOCRT_ARM_ADDR2LINE="${ARM_ADDR2LINE}"
                             FOCRT_FW_SELFTEST_ELF="${FOCRT_M4_BUILD_DIR}/images/fw_selftest.elf")
endif()
