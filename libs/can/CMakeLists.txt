# libs/can (host only): the bus interface, the shared-memory SimBus, the SocketCAN backend, bit timing and
# candump logs.
add_library(focrt_can STATIC
  src/bit_timing.cpp
  src/candump.cpp
  src/frame.cpp
  src/sim_bus.cpp
  src/socket_can.cpp)
add_library(focrt::can ALIAS focrt_can)
target_include_directories(focrt_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_can PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
target_link_libraries(focrt_can PUBLIC Threads::Threads rt)
