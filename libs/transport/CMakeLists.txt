# libs/transport (host only): the cycle logic of focrt-can-transport — per-cycle frames (vetted command +
# query), reply collection with a deadline, staleness, joint <-> controller units, the diagnostic proxy.
# libs/protocol is linked PRIVATE with its headers exported by hand: its INTERFACE target carries the MCU
# flags (-fno-rtti -fno-exceptions), which must not reach the apps that also include iceoryx (typeid).
focrt_library(transport SOURCES src/frames.cpp src/cycle.cpp src/diagnostic_exchange.cpp src/setup.cpp)
target_include_directories(focrt_transport PUBLIC ${PROJECT_SOURCE_DIR}/libs/protocol/include)
target_link_libraries(focrt_transport PUBLIC focrt::can focrt::interfaces focrt::config focrt::rt
                                      PRIVATE focrt::protocol)
