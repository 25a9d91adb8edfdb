#include "focrt/fw/can/host/frame_text.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "focrt/can/candump.hpp"
#include "focrt/protocol/can_id.hpp"

namespace focrt::fw::can::host {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string_view next_token(std::string_view& s) {
  s = trim(s);
  std::size_t n = 0;
  while (n < s.size() && !std::isspace(static_cast<unsigned char>(s[n]))) ++n;
  const std::string_view t = s.substr(0, n);
  s.remove_prefix(n);
  return t;
}

LineParse fail(std::size_t line, std::string field, std::string message) {
  LineParse p;
  p.error = {line, std::move(field), std::move(message)};
  return p;
}

LineParse from_log_record(const focrt::can::LogRecord& r, LineStyle style, std::size_t line) {
  if (r.is_error) return fail(line, "id", "error frames cannot be sent to a controller");
  InputLine in;
  in.kind = InputLine::Kind::kFrame;
  in.style = style;
  in.frame = r.frame;
  in.time_us = r.time_us;
  in.interface = r.interface;
  LineParse p;
  p.line = std::move(in);
  return p;
}

}  // namespace

std::string LineError::to_string() const {
  return "line " + std::to_string(line) + ": " + field + ": " + message;
}

LineParse parse_input_line(std::string_view text, std::size_t line_number) {
  const std::string_view t = trim(text);
  if (t.empty() || t.front() == '#') {
    LineParse p;
    p.line = InputLine{};
    return p;
  }
  if (t.front() == '(') {
    focrt::can::LogError e;
    const auto r = focrt::can::parse_log_line(t, line_number, &e);
    if (!r) return fail(line_number, e.field, e.message);
    return from_log_record(*r, LineStyle::kCandump, line_number);
  }
  std::string_view rest = t;
  const std::string_view first = next_token(rest);
  if (first == "wait") {
    const std::string seconds(next_token(rest));
    char* end = nullptr;
    const double s = std::strtod(seconds.c_str(), &end);
    if (seconds.empty() || end != seconds.c_str() + seconds.size() || !std::isfinite(s) || s < 0.0) {
      return fail(line_number, "seconds", "'wait' needs a non-negative number of seconds");
    }
    if (!trim(rest).empty()) return fail(line_number, "seconds", "unexpected text after the seconds");
    InputLine in;
    in.kind = InputLine::Kind::kWait;
    in.wait_s = s;
    LineParse p;
    p.line = std::move(in);
    return p;
  }
  if (t.find('#') != std::string_view::npos && rest.empty()) {
    // cansend form: the frame part of a candump line, parsed by the same reader.
    const std::string as_log = "(0.000000) can0 " + std::string(t);
    focrt::can::LogError e;
    const auto r = focrt::can::parse_log_line(as_log, line_number, &e);
    if (!r) return fail(line_number, e.field, e.message);
    return from_log_record(*r, LineStyle::kCansend, line_number);
  }
  return fail(line_number, "command", "not a frame: expected '(ts) iface ID##Fhex', 'ID##Fhex' or 'wait S'");
}

std::string format_frame_line(LineStyle style, const focrt::can::Frame& frame, std::int64_t time_us,
                              std::string_view interface) {
  focrt::can::LogRecord r;
  r.time_us = time_us;
  r.interface = std::string(interface);
  r.frame = frame;
  const std::string line = focrt::can::format_log_line(r);
  if (style == LineStyle::kCandump) return line;
  // cansend: the frame part only (after "(ts) iface ").
  const auto first_space = line.find(' ');
  const auto second_space = line.find(' ', first_space + 1);
  return line.substr(second_space + 1);
}

}  // namespace focrt::fw::can::host
