# Multi-process SimBus test and the SocketCAN backend inside a Debian kernel under QEMU.
focrt_add_gtest(NAME test_can_simbus_processes LABEL integration RUN_SERIAL TIMEOUT 120
  SOURCES simbus_two_process_test.cpp LIBS focrt::can)

# One static executable, no sanitizers (the initramfs has no libc and no ASan runtime), built from the
# library's own sources and the shared bus contract.
find_library(FOCRT_GTEST_STATIC NAMES libgtest.a)
get_property(can_sources GLOBAL PROPERTY FOCRT_CAN_SOURCES)
get_property(can_include GLOBAL PROPERTY FOCRT_CAN_INCLUDE)
if(FOCRT_GTEST_STATIC AND can_sources)
  add_executable(can_socketcan_static socketcan_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/can/bus_contract_test.cpp
                 ${can_sources})
  target_include_directories(can_socketcan_static PRIVATE ${can_include} ${CMAKE_SOURCE_DIR}/tests/unit/can)
  target_compile_options(can_socketcan_static PRIVATE -fno-sanitize=all)
  target_link_options(can_socketcan_static PRIVATE -fno-sanitize=all -static -pthread)
  target_link_libraries(can_socketcan_static PRIVATE ${FOCRT_GTEST_STATIC})

  # Kernel, modules and initramfs are cached here between runs (the kernel .deb comes from Debian's archive).
  set(qemu_cache ${CMAKE_BINARY_DIR}/qemu-kernel)
  add_test(NAME can_socketcan_qemu
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qemu/run_socketcan_qemu.sh
                   --binary $<TARGET_FILE:can_socketcan_static> --cache ${qemu_cache})
  set_tests_properties(can_socketcan_qemu PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 400)

  # focrt-fw-sim serving ids 1 and 2 on vcan0 inside the same kernel, driven by can-utils only.
  if(TARGET focrt-fw-sim)
    add_test(NAME fw_sim_socketcan_qemu
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qemu/run_socketcan_qemu.sh
                     --guest-script ${CMAKE_CURRENT_SOURCE_DIR}/qemu/fw_sim_guest.sh
                     --include $<TARGET_FILE:focrt-fw-sim> --cache ${qemu_cache} --timeout 360)
    set_tests_properties(fw_sim_socketcan_qemu PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 400)
  endif()
else()
  message(WARNING "libgtest.a not found: the SocketCAN QEMU test is not built (install libgtest-dev)")
endif()
