# firmware/hal: the hardware-layer interface the servo is written against (a concept, header-only).
add_library(focrt_fw_hal INTERFACE)
add_library(focrt::fw_hal ALIAS focrt_fw_hal)
target_include_directories(focrt_fw_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_fw_hal INTERFACE cxx_std_20)
focrt_freestanding(focrt_fw_hal)
