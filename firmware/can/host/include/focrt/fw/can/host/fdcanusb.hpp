// The fdcanusb USB line protocol, adapter side, as the mjbots fdcanusb documents it (README "USB CDC
// Protocol") and as moteus clients speak it: one command per line, answered by optional response lines and
// a final `OK` or `ERR <reason>`; received frames reported as `rcv <HEXID> <HEXDATA> E|e B|b F|f R|r`.
//   can send|std|ext ID HEX [FLAGS]   FLAGS: B/b bit-rate switch on/off, F/f FD/classic, E/e extended/
//                                     standard id, R/r remote/data; any combination, spaces optional
//   can on | can off | can status | can config
//   conf get KEY | conf set KEY VALUE | conf enumerate | conf load | conf write | conf default
// Optional integrity as in moteus' clients and its UART fdcanusb emulation: a line may end in ` *XX`, the
// CRC-8 (polynomial 0x97) of everything before the '*'. Once one valid checksum arrives, every later input
// line must carry one (else `ERR checksum`) and every output line carries one. A wrong checksum is always
// `ERR checksum`. No line ever ends the session: each bad one is answered `ERR` and counted by the caller.
// Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "focrt/can/frame.hpp"

namespace focrt::fw::can::host {

// CRC-8 of the line checksum: polynomial x^8+x^7+x^4+x^2+x+1 (0x97), initial value 0, MSB first, not
// reflected, no final xor.
[[nodiscard]] std::uint8_t fdcanusb_crc8(std::string_view text);

// `line` + " *XX" with XX the upper-case CRC-8 of `line` + " ".
[[nodiscard]] std::string with_checksum(std::string_view line);

// Why a line was refused: the text after `ERR ` that the adapter answers, and focrt's own field and detail
// for the operator's log.
struct LineFault {
  std::string reply;   // "unknown flag", "bad id", "data invalid length", "invalid data", "checksum", ...
  std::string field;   // "checksum", "command", "id", "data", "flags", "key", "value", "state"
  std::string detail;  // what exactly was wrong
};

// What a `can send` without B/b or F/f flags uses: the adapter's can.bitrate_switch / can.fdcan_frame.
struct FrameDefaults {
  bool fd = true;
  bool brs = true;
};

struct SendParse {
  std::optional<focrt::can::Frame> frame;  // set when the command is valid
  LineFault fault;                         // otherwise
};

// `can VERB ARGS` with VERB one of send, std, ext and ARGS "ID HEX [FLAGS]". Payloads that are not a CAN-FD
// length are padded to the next one with 0x50 (the register protocol's NOP); classic frames carry 0..8
// bytes. Remote frames are refused (the register protocol has none).
[[nodiscard]] SendParse parse_can_send(std::string_view verb, std::string_view args, FrameDefaults defaults);

// A frame as the fdcanusb reports it: `rcv <HEXID> <HEXDATA> E|e B|b F|f R|r`, upper-case hex, the id in
// whole bytes (0x100 -> "0100"), no checksum.
[[nodiscard]] std::string format_rcv_line(const focrt::can::Frame& frame);

// One simulated fdcanusb: bus state, its configuration values and the checksum mode. It puts frames on
// the bus through the caller's deliver function, which returns the controller's reply if there is one.
class FdcanusbAdapter {
 public:
  using Deliver = std::function<std::optional<focrt::can::Frame>(const focrt::can::Frame&)>;

  struct Outcome {
    bool refused = false;  // answered ERR
    LineFault fault;       // why, when refused
    bool sent = false;     // a frame went onto the bus
  };

  FdcanusbAdapter();

  // One line from the client without its line ending. Appends the answer lines (without line endings,
  // with checksums when they are on) to `out`: the command's response lines, then OK or ERR, then the
  // `rcv` line of the reply a sent frame drew.
  Outcome handle(std::string_view line, const Deliver& deliver, std::vector<std::string>& out);

  // Answers ERR for a line refused before it reached the adapter (e.g. one longer than a client may send).
  Outcome refuse(std::vector<std::string>& out, LineFault fault) const;

  [[nodiscard]] bool checksum_active() const { return checksum_active_; }
  [[nodiscard]] bool bus_on() const { return bus_on_; }

 private:
  using Values = std::vector<std::pair<std::string, std::string>>;  // conf key -> value text

  Outcome can_command(std::string_view rest, const Deliver& deliver, std::vector<std::string>& out);
  Outcome conf_command(std::string_view rest, std::vector<std::string>& out);
  void emit(std::vector<std::string>& out, std::string_view text) const;
  [[nodiscard]] const std::string* value(std::string_view key) const;
  [[nodiscard]] long long integer(std::string_view key) const;
  void start_bus();

  Values defaults_;
  Values values_;
  Values saved_;
  FrameDefaults frame_defaults_;  // taken from the values at bus on, as the fdcanusb does
  bool bus_on_ = false;
  bool checksum_active_ = false;
};

}  // namespace focrt::fw::can::host
