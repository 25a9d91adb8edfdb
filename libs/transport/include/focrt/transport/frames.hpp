// The transport's frames: per motor and cycle ONE CAN-FD frame that carries the vetted command (if there
// is one to send) followed by the telemetry query, reply requested; and the conversion of a reply into a
// MotorState in joint units. Frames are built with libs/protocol's client builders and parsed with its
// reply parser; the unit conversion is units.hpp's. The compact wire format (int16 registers where the
// resolution and range suffice) keeps a command+query frame and its reply at 32 bytes each, which is what
// makes six motors per bus fit a 1 kHz cycle as closely as CAN-FD allows (docs/transport-and-sim.md).
// Nothing here talks to a bus, keeps state or allocates.
#pragma once

#include <cstdint>

#include "focrt/can/frame.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/protocol/client.hpp"
#include "focrt/transport/units.hpp"

namespace focrt::transport {

struct WireFormat {
  protocol::PositionFormat position{};
  protocol::CurrentFormat current{};
  protocol::QueryFormat query{};
};

// int16 everywhere on the cyclic path. Ranges at int16 (REFERENCE-FACTS): position ±3.2767 rev,
// velocity ±8.19 rev/s, torque ±327 N·m, current ±3276 A, watchdog ±32.7 s; kp/kd scales ±1 (a command
// with a scale beyond ±1 switches those two registers to float for that frame, see build_cycle_frame).
[[nodiscard]] WireFormat compact_wire_format();
// float32 everywhere (exact values, larger frames).
[[nodiscard]] WireFormat float_wire_format();

// CAN id of a host → motor frame with the reply bit.
[[nodiscard]] std::uint32_t request_can_id(std::uint8_t host_id, std::uint8_t motor_id);

// Fills `out` with one frame to `motor_id`: the command `cmd` (nullptr = query only) converted to
// controller units through `m`, then the query. Modes a MotorCommand may carry: kStopped, kBrake,
// kZeroVelocity, kPosition, kCurrent; any other mode, or a command that does not fit, makes the frame
// query-only and returns false (the query is always sent). Position-mode rules: max_torque_Nm > 0 and
// watchdog_timeout_s > 0 are sent (NaN is sent as NaN = "none"); 0 or negative means "not sent", i.e.
// the firmware's configured default (servo.default_timeout_s), because a zero watchdog would expire at once.
bool build_cycle_frame(const interfaces::MotorCommand* cmd, const JointMapping& m, std::uint8_t host_id,
                       std::uint8_t motor_id, const WireFormat& format, can::Frame& out);

// A frame that only stops the motor (mode 0), reply requested.
void build_stop_frame(std::uint8_t host_id, std::uint8_t motor_id, can::Frame& out);

// Reply → MotorState (joint units). Returns false (out untouched) for a frame that does not parse or
// carries no mode register.
bool apply_reply(std::span<const std::uint8_t> payload, const JointMapping& m, interfaces::MotorState& out);

}  // namespace focrt::transport
