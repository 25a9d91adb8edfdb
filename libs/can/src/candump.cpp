#include "focrt/can/candump.hpp"

#include <cstdio>

namespace focrt::can {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000;
constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void put_hex(std::string& s, std::uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) s.push_back(kHex[(v >> (4 * i)) & 0xf]);
}

std::optional<LogRecord> fail(LogError* error, std::size_t line, const char* field, std::string message) {
  if (error != nullptr) *error = LogError{line, field, std::move(message)};
  return std::nullopt;
}

bool parse_decimal(std::string_view s, std::int64_t* out) {
  if (s.empty() || s.size() > 12) return false;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  *out = v;
  return true;
}

}  // namespace

std::string format_log_line(const LogRecord& r) {
  char ts[40];
  std::snprintf(ts, sizeof(ts), "(%010lld.%06lld) ", static_cast<long long>(r.time_us / 1'000'000),
                static_cast<long long>(r.time_us % 1'000'000));
  std::string s = ts;
  s += r.interface;
  s.push_back(' ');
  if (r.is_error) {
    put_hex(s, kErrFlag | (r.error.classes & error_class::kAll), 8);
    s.push_back('#');
    for (std::uint8_t b : r.error.data) put_hex(s, b, 2);
    return s;
  }
  const Frame& f = r.frame;
  put_hex(s, f.id, f.extended ? 8 : 3);
  s.push_back('#');
  if (f.fd) {
    s.push_back('#');
    s.push_back(kHex[(f.brs ? 1 : 0) | (f.esi ? 2 : 0)]);
  }
  for (std::uint8_t i = 0; i < f.len; ++i) put_hex(s, f.data[i], 2);
  return s;
}

std::optional<LogRecord> parse_log_line(std::string_view line, std::size_t n, LogError* error) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  LogRecord r;
  // (seconds.micros)
  if (line.empty() || line[0] != '(')
    return fail(error, n, "timestamp", "expected '(' at the start of the line");
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return fail(error, n, "timestamp", "missing ')'");
  const std::string_view ts = line.substr(1, close - 1);
  const std::size_t dot = ts.find('.');
  std::int64_t sec = 0;
  std::int64_t usec = 0;
  if (dot == std::string_view::npos || !parse_decimal(ts.substr(0, dot), &sec) || ts.size() - dot - 1 != 6 ||
      !parse_decimal(ts.substr(dot + 1), &usec)) {
    return fail(error, n, "timestamp",
                "expected (seconds.micros) with 6 digits of microseconds, got '" + std::string(ts) + "'");
  }
  r.time_us = sec * 1'000'000 + usec;
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest[0] != ' ')
    return fail(error, n, "interface", "expected a space after the timestamp");
  rest.remove_prefix(1);
  const std::size_t space = rest.find(' ');
  if (space == 0 || space == std::string_view::npos)
    return fail(error, n, "interface", "missing interface name");
  r.interface = std::string(rest.substr(0, space));
  if (r.interface.size() > 15) return fail(error, n, "interface", "interface name longer than 15 characters");
  std::string_view frame = rest.substr(space + 1);
  if (frame.find(' ') != std::string_view::npos) {
    return fail(error, n, "data", "unexpected text after the frame");
  }
  const std::size_t hash = frame.find('#');
  if (hash == std::string_view::npos) return fail(error, n, "separator", "missing '#' after the identifier");
  const std::string_view id_text = frame.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) {
    return fail(
        error, n, "id",
        "identifier must have 3 (standard) or 8 (extended) hex digits, got '" + std::string(id_text) + "'");
  }
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) return fail(error, n, "id", "not a hex digit in identifier '" + std::string(id_text) + "'");
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  std::string_view data = frame.substr(hash + 1);
  bool fd = false;
  std::uint8_t flags = 0;
  if (!data.empty() && data[0] == '#') {
    fd = true;
    if (data.size() < 2 || hex_value(data[1]) < 0) {
      return fail(error, n, "flags", "'##' must be followed by one hex flags digit");
    }
    flags = static_cast<std::uint8_t>(hex_value(data[1]));
    data.remove_prefix(2);
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    return fail(error, n, "data", "remote frames are not supported");
  }
  if (data.size() % 2 != 0) return fail(error, n, "data", "odd number of hex digits");
  const std::size_t len = data.size() / 2;
  const bool is_err = id_text.size() == 8 && (id & kErrFlag) != 0;
  if (fd ? !is_fd_length(len) : len > kMaxClassicLen) {
    return fail(error, n, "data",
                std::to_string(len) + " bytes is not a valid " + (fd ? "CAN-FD" : "classic CAN") + " length");
  }
  std::array<std::uint8_t, kMaxFdLen> bytes{};
  for (std::size_t i = 0; i < len; ++i) {
    const int hi = hex_value(data[2 * i]);
    const int lo = hex_value(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return fail(error, n, "data", "not a hex digit in data byte " + std::to_string(i));
    bytes[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  if (is_err) {
    if (fd || len != 8) return fail(error, n, "data", "an error frame carries exactly 8 classic data bytes");
    if ((id & ~kErrFlag) > error_class::kAll) return fail(error, n, "id", "unknown error class bits");
    r.is_error = true;
    r.error.classes = id & ~kErrFlag;
    std::copy(bytes.begin(), bytes.begin() + 8, r.error.data.begin());
    return r;
  }
  Frame& f = r.frame;
  f.extended = id_text.size() == 8;
  if (f.extended && id > kMaxExtendedId)
    return fail(error, n, "id", "flag bits set in an extended identifier");
  if (!f.extended && id > kMaxStandardId) return fail(error, n, "id", "standard identifier above 0x7FF");
  f.id = id;
  f.fd = fd;
  f.brs = (flags & 1) != 0;
  f.esi = (flags & 2) != 0;
  f.len = static_cast<std::uint8_t>(len);
  f.data = bytes;
  return r;
}

LogParse parse_log(std::string_view text) {
  LogParse out;
  std::size_t line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const std::size_t nl = text.find('\n');
    const std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (line.empty() || line == "\r") continue;
    LogError e;
    auto r = parse_log_line(line, line_no, &e);
    if (!r) {
      out.error = e;
      return out;
    }
    out.records.push_back(std::move(*r));
  }
  return out;
}

std::string format_log(const std::vector<LogRecord>& records) {
  std::string s;
  for (const LogRecord& r : records) {
    s += format_log_line(r);
    s.push_back('\n');
  }
  return s;
}

}  // namespace focrt::can
