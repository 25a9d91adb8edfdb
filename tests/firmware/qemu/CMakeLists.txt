# Firmware images built by the cross preset (m4), run under qemu-system-arm by the host CTest (label firmware).
# focrt_add_qemu_test(IMAGE name [EXPECT status] [TIMEOUT s]) runs ${FOCRT_M4_BUILD_DIR}/images/name.elf.
if(NOT FOCRT_M4_BUILD_DIR)
  message(STATUS "FOCRT_M4_BUILD_DIR not set: firmware-under-QEMU tests not registered")
  return()
endif()
find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)

function(focrt_add_qemu_test)
  cmake_parse_arguments(Q "" "IMAGE;EXPECT;TIMEOUT" "" ${ARGN})
  if(NOT Q_EXPECT)
    set(Q_EXPECT 0)
  endif()
  if(NOT Q_TIMEOUT)
    set(Q_TIMEOUT 180)
  endif()
  add_test(NAME qemu_${Q_IMAGE} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.sh
                                        ${FOCRT_M4_BUILD_DIR}/images/${Q_IMAGE}.elf ${Q_EXPECT})
  set_tests_properties(qemu_${Q_IMAGE} PROPERTIES LABELS firmware TIMEOUT ${Q_TIMEOUT})
endfunction()

focrt_add_qemu_test(IMAGE m4_smoke)
focrt_add_qemu_test(IMAGE m4_exit_status EXPECT 5)
file(GLOB extra_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${extra_lists})
  include(${f})  # one file per image family, e.g. firmware_selftest.cmake
endforeach()
focrt_add_qemu_test(IMAGE libs_selftest)
focrt_add_qemu_test(IMAGE fw_can_selftest)
