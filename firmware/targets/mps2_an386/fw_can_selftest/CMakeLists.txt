# fw_can_selftest: the register server and diagnostic console (libs/protocol + firmware/can) on the MCU.
focrt_add_m4_image(NAME fw_can_selftest SOURCES fw_can_selftest.cpp LIBS focrt::fw_can focrt::fw_app focrt::motor)
target_include_directories(fw_can_selftest PRIVATE ${PROJECT_SOURCE_DIR}/firmware/targets/sil/include)
target_compile_options(fw_can_selftest PRIVATE -O2 -fno-math-errno)
