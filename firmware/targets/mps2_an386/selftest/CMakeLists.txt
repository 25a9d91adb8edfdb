# fw_selftest: the firmware servo closed-loop against the float32 plant on the emulated Cortex-M4F.
focrt_add_m4_image(NAME fw_selftest SOURCES selftest.cpp LIBS focrt::fw_app focrt::motor)
target_include_directories(fw_selftest PRIVATE ${PROJECT_SOURCE_DIR}/firmware/targets/sil/include)
# The ISR is the hot path: optimise for speed (the preset's MinSizeRel default is -Os), no errno from sqrt.
target_compile_options(fw_selftest PRIVATE -O2 -fno-math-errno -g)
