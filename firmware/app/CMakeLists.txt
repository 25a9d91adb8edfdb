# firmware/app: the target-independent servo (ISR step, modes, faults, config), header-only, freestanding.
add_library(focrt_fw_app INTERFACE)
add_library(focrt::fw_app ALIAS focrt_fw_app)
target_include_directories(focrt_fw_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(focrt_fw_app INTERFACE focrt::fw_hal focrt::foc focrt::control focrt::protocol)
target_compile_features(focrt_fw_app INTERFACE cxx_std_20)
focrt_freestanding(focrt_fw_app)
