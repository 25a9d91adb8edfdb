# firmware/: the motor controller's inner loop.
#   app/      target-independent servo (FOC ISR step, modes, faults), freestanding
#   hal/      the hardware-layer interface the app is written against
#   targets/  sil (host: hardware layer backed by the libs/motor plant) and mps2_an386 (Cortex-M4F)
foreach(dir hal app can)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(targets/mps2_an386)
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/targets/sil/CMakeLists.txt)
  add_subdirectory(targets/sil)
endif()
