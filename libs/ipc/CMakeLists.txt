# libs/ipc: typed iceoryx channels for the focrt message types, observer rings, RouDi detection and control.
find_package(iceoryx_posh CONFIG REQUIRED)
focrt_library(ipc SOURCES src/runtime.cpp src/roudi_watchdog.cpp src/observer_ring.cpp)
target_link_libraries(focrt_ipc PUBLIC iceoryx_posh::iceoryx_posh focrt::interfaces focrt::rt)
