# libs/sim (host only): the simulated robot hardware of focrt-motor-sim — SimulatedControllers on their
# buses with per-joint loads or the two-link leg, and the real-time pacing with per-bus frame reception.
# The firmware side is linked PRIVATE with its headers exported by hand: the freestanding INTERFACE targets
# carry the MCU flags (-fno-rtti -fno-exceptions), which must not reach apps that include iceoryx (typeid).
focrt_library(sim SOURCES src/sim_rig.cpp src/sim_runner.cpp)
target_include_directories(focrt_sim PUBLIC
  ${PROJECT_SOURCE_DIR}/firmware/can/host/include ${PROJECT_SOURCE_DIR}/firmware/can/include
  ${PROJECT_SOURCE_DIR}/firmware/app/include ${PROJECT_SOURCE_DIR}/firmware/hal/include
  ${PROJECT_SOURCE_DIR}/firmware/targets/sil/include ${PROJECT_SOURCE_DIR}/libs/foc/include
  ${PROJECT_SOURCE_DIR}/libs/control/include ${PROJECT_SOURCE_DIR}/libs/motor/include
  ${PROJECT_SOURCE_DIR}/libs/protocol/include)
find_package(Threads REQUIRED)
target_link_libraries(focrt_sim PUBLIC focrt::can focrt::config focrt::rt focrt::interfaces Threads::Threads
                                PRIVATE focrt::fw_can_host)
