// candump log files as can-utils writes them with `candump -l` / `-L`:
//   (1700000000.123456) can0 123#DEADBEEF        classic frame, 3-digit standard id
//   (1700000000.123456) can0 00008001##1DEADBEEF FD frame: '##', one hex flags nibble (1 BRS, 2 ESI), data
//   (1700000000.123456) can0 20000040#0000000000000000  error frame (CAN_ERR_FLAG in an 8-digit id)
// Extended ids are written with 8 hex digits. The reader reports the line and field of the first malformed
// input; it never accepts a line it cannot represent exactly (remote frames are rejected).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/can/frame.hpp"

namespace focrt::can {

struct LogRecord {
  std::int64_t time_us = 0;  // seconds * 1e6 + microseconds, as candump prints it (wall clock)
  std::string interface;
  bool is_error = false;
  Frame frame;
  ErrorFrame error;
};

struct LogError {
  std::size_t line = 0;  // 1-based
  std::string field;     // "timestamp", "interface", "id", "separator", "flags", "data"
  std::string message;
};

// One log line, without the newline.
[[nodiscard]] std::string format_log_line(const LogRecord& record);
// Parse one line; on failure fill *error (when given) with `line_number` and the offending field.
[[nodiscard]] std::optional<LogRecord> parse_log_line(std::string_view line, std::size_t line_number,
                                                      LogError* error);

struct LogParse {
  std::vector<LogRecord> records;
  std::optional<LogError> error;  // set: records holds the lines before the first malformed one
};
// Every line of a log; empty lines are skipped.
[[nodiscard]] LogParse parse_log(std::string_view text);
[[nodiscard]] std::string format_log(const std::vector<LogRecord>& records);

}  // namespace focrt::can
