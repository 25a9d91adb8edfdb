# Host-only parts of the firmware CAN side: SimulatedController (one SIL controller + its CAN node behind a
# can::Frame interface, for focrt-fw-sim and focrt-motor-sim), the frame text formats of focrt-fw-sim, the fdcanusb
# line protocol (adapter side) and the line sessions (script, terminal, pseudo-terminal) that serve it.
focrt_library(fw_can_host SOURCES src/frame_text.cpp src/fdcanusb.cpp src/line_session.cpp)
target_link_libraries(focrt_fw_can_host PUBLIC focrt::fw_can focrt::fw_sil focrt::can)
