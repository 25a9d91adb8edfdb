# libs/can (host only): the bus interface, the shared-memory SimBus, the SocketCAN backend, bit timing and
# candump logs.
set(focrt_can_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bit_timing.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/candump.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/frame.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sim_bus.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/socket_can.cpp)
focrt_library(can SOURCES ${focrt_can_sources})
# The SocketCAN test that boots in QEMU is one static, unsanitised executable built from these sources.
set_property(GLOBAL PROPERTY FOCRT_CAN_SOURCES ${focrt_can_sources})
set_property(GLOBAL PROPERTY FOCRT_CAN_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(focrt_can PUBLIC Threads::Threads rt)
