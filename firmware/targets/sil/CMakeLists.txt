# firmware/targets/sil: the hardware layer backed by the libs/motor plant, and the SilController
# (servo + plant) that tests, benchmarks and the simulated robot use. Header-only and freestanding, so the
# Cortex-M4F self-test image runs the very same closed loop.
focrt_library(fw_sil FREESTANDING)
target_link_libraries(focrt_fw_sil INTERFACE focrt::fw_app focrt::motor)
