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

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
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

LineParse parse_fdcanusb(std::string_view rest, std::size_t line) {
  const std::string_view id_text = next_token(rest);
  const std::string_view data_text = next_token(rest);
  if (id_text.empty()) return fail(line, "id", "missing CAN id after 'can send'");
  if (id_text.size() > 8) return fail(line, "id", "more than 8 hex digits");
  std::uint32_t id = 0;
  for (const char c : id_text) {
    const int d = hex_digit(c);
    if (d < 0) return fail(line, "id", "not a hex number: '" + std::string(id_text) + "'");
    id = (id << 4) | static_cast<std::uint32_t>(d);
  }
  if (id > focrt::can::kMaxExtendedId) return fail(line, "id", "above the 29-bit range");
  if (!trim(rest).empty())
    return fail(line, "flags", "unexpected text after the data: '" + std::string(trim(rest)) + "'");
  if (data_text.size() % 2 != 0) return fail(line, "data", "odd number of hex digits");
  if (data_text.size() / 2 > focrt::can::kMaxFdLen) return fail(line, "data", "more than 64 bytes");
  InputLine in;
  in.kind = InputLine::Kind::kFrame;
  in.style = LineStyle::kFdcanusb;
  in.frame.id = id;
  in.frame.extended = id > focrt::can::kMaxStandardId;
  in.frame.fd = true;
  in.frame.brs = true;
  std::size_t n = 0;
  for (std::size_t i = 0; i < data_text.size(); i += 2) {
    const int hi = hex_digit(data_text[i]);
    const int lo = hex_digit(data_text[i + 1]);
    if (hi < 0 || lo < 0) return fail(line, "data", "not hex at byte " + std::to_string(i / 2));
    in.frame.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  // fdcanusb pads a payload to the next CAN-FD length with the protocol's NOP byte.
  const auto padded = protocol::round_up_fd_length(n);
  for (std::size_t i = n; i < *padded; ++i) in.frame.data[i] = protocol::kNopByte;
  in.frame.len = static_cast<std::uint8_t>(*padded);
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
  if (first == "can") {
    const std::string_view verb = next_token(rest);
    if (verb != "send")
      return fail(line_number, "command",
                  "only 'can send' is understood, got 'can " + std::string(verb) + "'");
    return parse_fdcanusb(rest, line_number);
  }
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
  return fail(line_number, "command",
              "not a frame: expected '(ts) iface ID##Fhex', 'ID##Fhex', 'can send ID HEX' or 'wait S'");
}

std::string format_frame_line(LineStyle style, const focrt::can::Frame& frame, std::int64_t time_us,
                              std::string_view interface) {
  if (style == LineStyle::kFdcanusb) {
    static constexpr char kHex[] = "0123456789abcdef";
    char id[16];
    int n = 0;
    std::uint32_t v = frame.id;
    do {
      id[n++] = kHex[v & 0xfu];
      v >>= 4;
    } while (v != 0);
    std::string out = "rcv ";
    while (n > 0) out += id[--n];
    out += ' ';
    for (std::size_t i = 0; i < frame.len; ++i) {
      out += kHex[frame.data[i] >> 4];
      out += kHex[frame.data[i] & 0xfu];
    }
    return out;
  }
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
