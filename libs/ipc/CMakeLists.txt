# libs/ipc: typed iceoryx channels for the focrt message types, observer rings, RouDi detection and control.
find_package(iceoryx_posh CONFIG REQUIRED)
add_library(focrt_ipc STATIC src/runtime.cpp src/roudi_watchdog.cpp src/observer_ring.cpp)
add_library(focrt::ipc ALIAS focrt_ipc)
target_include_directories(focrt_ipc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_ipc PUBLIC cxx_std_20)
target_link_libraries(focrt_ipc PUBLIC iceoryx_posh::iceoryx_posh focrt::interfaces focrt::rt)
