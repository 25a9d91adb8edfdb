#include "focrt/fw/can/host/fdcanusb.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>

#include "focrt/protocol/can_id.hpp"

namespace focrt::fw::can::host {

namespace {

constexpr char kUpperHex[] = "0123456789ABCDEF";

// The simulated adapter's CAN peripheral clock (the fdcanusb's STM32G4 runs its FDCAN at 85 MHz).
constexpr long long kCanClockHz = 85'000'000;
constexpr int kFilterCount = 16;

bool is_space(char c) {
  return std::isspace(static_cast<unsigned char>(c)) != 0;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view next_token(std::string_view& s) {
  s = trim(s);
  std::size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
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

// The pieces joined, built by appending (GCC 12 warns falsely on "literal" + std::string).
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (const auto p : parts) s.append(p);
  return s;
}

SendParse fail(std::string reply, std::string field, std::string detail) {
  SendParse p;
  p.fault = {std::move(reply), std::move(field), std::move(detail)};
  return p;
}

std::optional<double> number(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The fdcanusb's configuration items ("can." group) with its firmware defaults.
std::vector<std::pair<std::string, std::string>> default_values() {
  std::vector<std::pair<std::string, std::string>> v = {
      {"can.bitrate", "1000000"},
      {"can.fd_bitrate", "5000000"},
      {"can.sample_point", "0.666"},
      {"can.fd_sample_point", "0.666"},
      {"can.automatic_retransmission", "1"},
      {"can.fdcan_frame", "1"},
      {"can.bitrate_switch", "1"},
      {"can.restricted_mode", "0"},
      {"can.bus_monitor", "0"},
      {"can.loopback", "0"},
      {"can.termination", "1"},
      {"can.autostart", "1"},
      {"can.autorecover", "0"},
      {"can.delay_compensation", "1"},
      {"can.tdc_offset", "13"},
      {"can.tdc_filter", "1"},
      {"can.global.std_action", "0"},
      {"can.global.ext_action", "0"},
      {"can.global.remote_std_action", "0"},
      {"can.global.remote_ext_action", "0"},
  };
  for (int i = 0; i < kFilterCount; ++i) {
    const std::string p = "can.filter." + std::to_string(i) + ".";
    for (const char* f : {"id1", "id2", "mode", "type", "action"}) v.emplace_back(p + f, "0");
  }
  for (const char* r : {"can.rate.", "can.fdrate."}) {
    for (const char* f : {"prescaler", "sync_jump_width", "time_seg1", "time_seg2"})
      v.emplace_back(std::string(r) + f, "-1");
  }
  v.emplace_back("can.cancel_all_ms", "50");
  return v;
}

// Bit timing for `can config`: the smallest prescaler whose time quanta divide the bit exactly, the sample
// point rounded to a whole quantum (seg1 includes the propagation segment; sjw = seg2).
struct Timing {
  long long prescaler = 0, sjw = 0, seg1 = 0, seg2 = 0;
};
std::optional<Timing> bit_timing(long long bitrate, double sample_point) {
  if (bitrate <= 0 || !(sample_point > 0.0 && sample_point < 1.0)) return std::nullopt;
  for (long long p = 1; p <= 32; ++p) {
    if (kCanClockHz % (p * bitrate) != 0) continue;
    const long long tq = kCanClockHz / (p * bitrate);
    if (tq < 4 || tq > 385) continue;
    Timing t;
    t.prescaler = p;
    t.seg1 = std::llround(sample_point * static_cast<double>(tq)) - 1;
    t.seg2 = tq - 1 - t.seg1;
    t.sjw = t.seg2;
    if (t.seg1 < 1 || t.seg2 < 1) continue;
    return t;
  }
  return std::nullopt;
}

}  // namespace

std::uint8_t fdcanusb_crc8(std::string_view text) {
  std::uint8_t crc = 0;
  for (const char ch : text) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80u) != 0 ? static_cast<std::uint8_t>((crc << 1) ^ 0x97u)
                               : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return crc;
}

std::string with_checksum(std::string_view line) {
  std::string out(line);
  out += ' ';
  const std::uint8_t crc = fdcanusb_crc8(out);
  out += '*';
  out += kUpperHex[crc >> 4];
  out += kUpperHex[crc & 0xfu];
  return out;
}

SendParse parse_can_send(std::string_view verb, std::string_view args, FrameDefaults defaults) {
  const std::string_view id_text = next_token(args);
  const std::string_view data_text = next_token(args);
  if (data_text.empty())
    return fail("insufficient options", "data", cat({"'can ", verb, "' needs an id and hex data"}));

  bool fd = defaults.fd;
  bool brs = defaults.brs;
  std::optional<bool> extended;
  for (const char c : args) {
    switch (c) {
      case 'B':
        brs = true;
        break;
      case 'b':
        brs = false;
        break;
      case 'F':
        fd = true;
        break;
      case 'f':
        fd = false;
        break;
      case 'E':
        extended = true;
        break;
      case 'e':
        extended = false;
        break;
      case 'R':
        return fail("remote frames not supported", "flags",
                    "'R' asks for a remote frame; the register protocol has none");
      case 'r':
        break;
      default:
        if (is_space(c)) break;
        return fail("unknown flag", "flags",
                    cat({"'", std::string_view(&c, 1), "' is not one of B b F f E e R r"}));
    }
  }
  if (verb == "std") extended = false;
  if (verb == "ext") extended = true;

  if (id_text.size() > 8) return fail("bad id", "id", cat({"more than 8 hex digits: '", id_text, "'"}));
  std::uint32_t id = 0;
  for (const char c : id_text) {
    const int d = hex_digit(c);
    if (d < 0) return fail("bad id", "id", cat({"not a hex number: '", id_text, "'"}));
    id = (id << 4) | static_cast<std::uint32_t>(d);
  }
  if (id > focrt::can::kMaxExtendedId) return fail("bad id", "id", "above the 29-bit range");
  if (!extended) extended = id > focrt::can::kMaxStandardId;
  if (!*extended && id > focrt::can::kMaxStandardId)
    return fail("bad id", "id", "above the 11-bit range of a standard id");

  if (data_text.size() % 2 != 0) return fail("data invalid length", "data", "odd number of hex digits");
  const std::size_t n = data_text.size() / 2;
  if (n > focrt::can::kMaxFdLen)
    return fail("data invalid length", "data", std::to_string(n) + " bytes, more than 64");
  if (!fd && n > focrt::can::kMaxClassicLen)
    return fail("data invalid length", "data",
                std::to_string(n) + " bytes in a classic frame ('f'), more than 8");

  focrt::can::Frame f;
  f.id = id;
  f.extended = *extended;
  f.fd = fd;
  f.brs = fd && brs;
  for (std::size_t i = 0; i < n; ++i) {
    const int hi = hex_digit(data_text[2 * i]);
    const int lo = hex_digit(data_text[2 * i + 1]);
    if (hi < 0 || lo < 0) return fail("invalid data", "data", "not hex at byte " + std::to_string(i));
    f.data[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  std::size_t len = n;
  if (fd) {
    len = *protocol::round_up_fd_length(n);
    for (std::size_t i = n; i < len; ++i) f.data[i] = protocol::kNopByte;
  }
  f.len = static_cast<std::uint8_t>(len);
  SendParse p;
  p.frame = f;
  return p;
}

std::string format_rcv_line(const focrt::can::Frame& frame) {
  std::string out = "rcv ";
  auto hex = [&](std::uint8_t b) {
    out += kUpperHex[b >> 4];
    out += kUpperHex[b & 0xfu];
  };
  bool started = false;
  for (int shift = 24; shift >= 0; shift -= 8) {
    const auto b = static_cast<std::uint8_t>(frame.id >> shift);
    if (b != 0 || started || shift == 0) {
      hex(b);
      started = true;
    }
  }
  out += ' ';
  for (std::size_t i = 0; i < frame.len; ++i) hex(frame.data[i]);
  out += frame.extended ? " E" : " e";
  out += frame.brs ? " B" : " b";
  out += frame.fd ? " F" : " f";
  out += " r";
  return out;
}

FdcanusbAdapter::FdcanusbAdapter() : defaults_(default_values()), values_(defaults_), saved_(defaults_) {
  // can.autostart: the fdcanusb enters Bus On at power-on.
  if (integer("can.autostart") != 0) start_bus();
}

const std::string* FdcanusbAdapter::value(std::string_view key) const {
  for (const auto& [k, v] : values_) {
    if (k == key) return &v;
  }
  return nullptr;
}

long long FdcanusbAdapter::integer(std::string_view key) const {
  const std::string* v = value(key);
  const auto n = v ? number(*v) : std::nullopt;
  return n ? std::llround(*n) : 0;
}

void FdcanusbAdapter::start_bus() {
  frame_defaults_.fd = integer("can.fdcan_frame") != 0;
  frame_defaults_.brs = integer("can.bitrate_switch") != 0;
  bus_on_ = true;
}

void FdcanusbAdapter::emit(std::vector<std::string>& out, std::string_view text) const {
  out.push_back(checksum_active_ ? with_checksum(text) : std::string(text));
}

FdcanusbAdapter::Outcome FdcanusbAdapter::refuse(std::vector<std::string>& out, LineFault fault) const {
  emit(out, "ERR " + fault.reply);
  Outcome o;
  o.refused = true;
  o.fault = std::move(fault);
  return o;
}

FdcanusbAdapter::Outcome FdcanusbAdapter::handle(std::string_view line, const Deliver& deliver,
                                                 std::vector<std::string>& out) {
  // The checksum covers the line as the client wrote it up to the '*' (leading spaces included, as moteus
  // validates it); only the line ending and trailing spaces are not part of it.
  std::string_view l = line;
  while (!l.empty() && std::isspace(static_cast<unsigned char>(l.back()))) l.remove_suffix(1);
  const std::size_t star = l.rfind('*');
  const bool has_checksum = star != std::string_view::npos && star + 3 == l.size() &&
                            hex_digit(l[star + 1]) >= 0 && hex_digit(l[star + 2]) >= 0;
  if (has_checksum) {
    const auto claimed = static_cast<std::uint8_t>((hex_digit(l[star + 1]) << 4) | hex_digit(l[star + 2]));
    const std::uint8_t computed = fdcanusb_crc8(l.substr(0, star));
    if (claimed != computed) {
      char detail[64];
      std::snprintf(detail, sizeof detail, "line says *%02X, its CRC-8 is %02X", claimed, computed);
      return refuse(out, {"checksum", "checksum", detail});
    }
    checksum_active_ = true;
    l = trim(l.substr(0, star));
  } else if (checksum_active_) {
    return refuse(out,
                  {"checksum", "checksum", "missing: checksums are required once a client has sent one"});
  }

  std::string_view rest = l;
  const std::string_view first = next_token(rest);
  if (first == "can") return can_command(rest, deliver, out);
  if (first == "conf") return conf_command(rest, out);
  return refuse(out, {"unknown command", "command", cat({"'", first, "' is not can or conf"})});
}

FdcanusbAdapter::Outcome FdcanusbAdapter::can_command(std::string_view rest, const Deliver& deliver,
                                                      std::vector<std::string>& out) {
  const std::string_view verb = next_token(rest);
  if (verb == "send" || verb == "std" || verb == "ext") {
    if (!bus_on_) return refuse(out, {"not in BusOn state", "state", "'can on' first"});
    const SendParse p = parse_can_send(verb, rest, frame_defaults_);
    if (!p.frame) return refuse(out, p.fault);
    const auto reply = deliver ? deliver(*p.frame) : std::nullopt;
    emit(out, "OK");
    if (reply) emit(out, format_rcv_line(*reply));
    Outcome o;
    o.sent = true;
    return o;
  }
  if (!trim(rest).empty() && (verb == "on" || verb == "off" || verb == "status" || verb == "config"))
    return refuse(out, {"unknown subcommand", "command", cat({"'can ", verb, "' takes no arguments"})});
  if (verb == "on") {
    if (bus_on_) return refuse(out, {"already in BusOn", "state", "the bus is already on"});
    start_bus();
    emit(out, "OK");
    return {};
  }
  if (verb == "off") {
    if (!bus_on_) return refuse(out, {"already in BusOff", "state", "the bus is already off"});
    bus_on_ = false;
    emit(out, "OK");
    return {};
  }
  if (verb == "status") {
    if (!bus_on_) return refuse(out, {"not in BusOn", "state", "'can status' needs the bus on"});
    // A simulated bus has no errors: last error codes, error passive, warning, bus off, protocol exception
    // and the transmitter delay compensation value all zero.
    emit(out, "lec=0 dlec=0 err=0 warn=0 busoff=0 pexc=0 tdc=0");
    emit(out, "OK");
    return {};
  }
  if (verb == "config") {
    if (!bus_on_) return refuse(out, {"not in BusOn", "state", "'can config' needs the bus on"});
    const std::string* sp = value("can.sample_point");
    const std::string* fsp = value("can.fd_sample_point");
    const auto n = bit_timing(integer("can.bitrate"), sp ? number(*sp).value_or(0.0) : 0.0);
    const auto d = bit_timing(integer("can.fd_bitrate"), fsp ? number(*fsp).value_or(0.0) : 0.0);
    if (!n || !d)
      return refuse(out, {"bitrate not reachable", "value",
                          "can.bitrate / can.fd_bitrate do not divide the 85 MHz CAN clock"});
    char text[160];
    std::snprintf(text, sizeof text,
                  "clk=%lld np=%lld nsjw=%lld nts1=%lld nts2=%lld dp=%lld dsjw=%lld dts1=%lld dts2=%lld",
                  kCanClockHz, n->prescaler, n->sjw, n->seg1, n->seg2, d->prescaler, d->sjw, d->seg1,
                  d->seg2);
    emit(out, text);
    emit(out, "OK");
    return {};
  }
  return refuse(out, {"unknown subcommand", "command",
                      cat({"'can ", verb, "': expected send, std, ext, on, off, status or config"})});
}

FdcanusbAdapter::Outcome FdcanusbAdapter::conf_command(std::string_view rest, std::vector<std::string>& out) {
  const std::string_view verb = next_token(rest);
  if (verb == "get" || verb == "set") {
    const std::string_view key = next_token(rest);
    const std::string_view text = next_token(rest);
    if (key.empty())
      return refuse(out, {"insufficient options", "key", cat({"'conf ", verb, "' needs a key"})});
    std::string* v = nullptr;
    for (auto& [k, val] : values_) {
      if (k == key) v = &val;
    }
    // The fdcanusb's configuration answers (mjlib's persistent config): a key outside the adapter's one group
    // "can" is an unknown group; an unknown field in it cannot be read or set.
    if (v == nullptr && key.substr(0, key.find('.')) != "can")
      return refuse(out, {"unknown group", "key", cat({"'", key, "' is not in the adapter's group 'can'"})});
    if (v == nullptr) {
      return refuse(out, {verb == "get" ? "error reading" : "error setting", "key",
                          cat({"'", key, "' is not an adapter setting"})});
    }
    if (verb == "get") {
      if (!text.empty()) return refuse(out, {"too many arguments", "value", "'conf get' takes one key"});
      emit(out, *v);
      emit(out, "OK");
      return {};
    }
    if (text.empty()) return refuse(out, {"insufficient options", "value", "'conf set' needs a value"});
    if (!trim(rest).empty())
      return refuse(out, {"too many arguments", "value", "'conf set' takes a key and a value"});
    if (!number(text)) return refuse(out, {"error setting", "value", cat({"'", text, "' is not a number"})});
    *v = std::string(text);
    emit(out, "OK");  // takes effect at the next 'can on', as on the fdcanusb
    return {};
  }
  if (!trim(rest).empty() && (verb == "enumerate" || verb == "load" || verb == "write" || verb == "default"))
    return refuse(out, {"too many arguments", "command", cat({"'conf ", verb, "' takes no arguments"})});
  if (verb == "enumerate") {
    for (const auto& [k, v] : values_) emit(out, k + " " + v);
    emit(out, "OK");
    return {};
  }
  if (verb == "load") {
    values_ = saved_;
    emit(out, "OK");
    return {};
  }
  if (verb == "write") {
    saved_ = values_;  // kept for the life of the process: the simulated adapter has no flash
    emit(out, "OK");
    return {};
  }
  if (verb == "default") {
    values_ = defaults_;
    emit(out, "OK");
    return {};
  }
  return refuse(out, {"unknown subcommand", "command",
                      cat({"'conf ", verb, "': expected get, set, enumerate, load, write or default"})});
}

}  // namespace focrt::fw::can::host
