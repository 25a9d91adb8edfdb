# Host-only parts of the firmware CAN side: SimulatedController (one SIL controller + its CAN node behind a
# can::Frame interface, for focrt-fw-sim and focrt-motor-sim), the frame text formats of focrt-fw-sim, the fdcanusb
# line protocol (adapter side) and the line sessions (script, terminal, pseudo-terminal) that serve it.
add_library(focrt_fw_can_host STATIC src/frame_text.cpp src/fdcanusb.cpp src/line_session.cpp)
add_library(focrt::fw_can_host ALIAS focrt_fw_can_host)
target_include_directories(focrt_fw_can_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(focrt_fw_can_host PUBLIC focrt::fw_can focrt::fw_sil focrt::can)
target_compile_features(focrt_fw_can_host PUBLIC cxx_std_20)
