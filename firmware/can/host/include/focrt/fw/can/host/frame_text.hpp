// The can-utils line formats focrt-fw-sim reads and writes, one frame per line:
//   candump log   (1700000000.123456) can0 8001##1<hex>   (can-utils `candump -l`; timestamps used)
//   cansend       8001##1<hex>  or  123#<hex>              (the frame part of a candump line)
// plus blank lines, comments ('#' first) and `wait SECONDS` (advance simulated time). Replies are written
// in the style of the line that caused them: a candump line with the simulated timestamp or a cansend
// line. Parse errors name the line and the field. The fdcanusb protocol is fdcanusb.hpp. Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "focrt/can/frame.hpp"

namespace focrt::fw::can::host {

enum class LineStyle : std::uint8_t { kCandump, kCansend };

struct InputLine {
  enum class Kind : std::uint8_t { kNothing, kFrame, kWait } kind = Kind::kNothing;
  LineStyle style = LineStyle::kCansend;
  focrt::can::Frame frame{};
  std::int64_t time_us = 0;  // candump: the line's timestamp
  std::string interface;     // candump: the interface name
  double wait_s = 0.0;       // kWait
};

struct LineError {
  std::size_t line = 0;  // 1-based
  std::string field;     // "timestamp", "interface", "id", "separator", "flags", "data", "command", "seconds"
  std::string message;
  [[nodiscard]] std::string to_string() const;  // "line N: FIELD: MESSAGE"
};

struct LineParse {
  std::optional<InputLine> line;  // set on success
  LineError error;                // otherwise
};

[[nodiscard]] LineParse parse_input_line(std::string_view text, std::size_t line_number);

// One reply frame in `style`; `time_us` and `interface` are used by the candump style.
[[nodiscard]] std::string format_frame_line(LineStyle style, const focrt::can::Frame& frame,
                                            std::int64_t time_us, std::string_view interface);

}  // namespace focrt::fw::can::host
