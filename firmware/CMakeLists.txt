# firmware/: the motor controller's inner loop.
#   app/      target-independent servo (FOC ISR step, modes, faults), freestanding
#   hal/      the hardware-layer interface the app is written against
#   targets/  sil (host: hardware layer backed by the libs/motor plant) and mps2_an386 (Cortex-M4F)
add_subdirectory(hal)
add_subdirectory(app)
add_subdirectory(can)
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(targets/mps2_an386)
else()
  add_subdirectory(targets/sil)
endif()
