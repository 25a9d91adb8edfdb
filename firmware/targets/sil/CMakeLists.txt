# firmware/targets/sil: the hardware layer backed by the libs/motor plant, and the SilController
# (servo + plant) that tests, benchmarks and the simulated robot use. Header-only and freestanding, so the
# Cortex-M4F self-test image runs the very same closed loop.
add_library(focrt_fw_sil INTERFACE)
add_library(focrt::fw_sil ALIAS focrt_fw_sil)
target_include_directories(focrt_fw_sil INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(focrt_fw_sil INTERFACE focrt::fw_app focrt::motor)
target_compile_features(focrt_fw_sil INTERFACE cxx_std_20)
focrt_freestanding(focrt_fw_sil)
