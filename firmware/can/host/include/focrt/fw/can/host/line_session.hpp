// focrt-fw-sim's line mode: one simulated controller served one text line at a time, either from a script
// (a file or a pipe, simulated time advancing per line) or in real time on a terminal or a pseudo-terminal
// that a client opens as it would a USB fdcanusb (simulated time follows wall time while lines are awaited).
// A line is one of
//   - an fdcanusb command (`can send 8001 <hex> BF`, `can on`, `conf get can.bitrate`, ... see fdcanusb.hpp),
//     answered as the fdcanusb answers it, checksums included;
//   - a candump log line `(ts) iface ID##Fhex` or a cansend frame `ID##Fhex` / `ID#hex` (frame_text.hpp),
//     answered in its own style;
//   - `wait SECONDS` (scripts only: advance simulated time), a blank line or a `#` comment.
// A bad line never ends the session: an fdcanusb line is answered `ERR <reason>` (as the adapter does),
// every refusal is named on the log with its line number, field and detail, and counted. A script's exit
// status says whether every line was accepted. Host only.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "focrt/can/frame.hpp"
#include "focrt/fw/can/host/fdcanusb.hpp"
#include "focrt/protocol/frame_parser.hpp"

namespace focrt::fw::can::host {

// What a line session drives: a controller that answers frames on a simulated clock.
class FrameServer {
 public:
  virtual ~FrameServer() = default;
  virtual std::optional<focrt::can::Frame> on_frame(const focrt::can::Frame& frame) = 0;
  virtual void advance(double seconds) = 0;
  [[nodiscard]] virtual double time_s() const = 0;
  // Why the last frame addressed to the controller was not applied; empty when it was (or was not ours).
  [[nodiscard]] virtual std::string refusal() const = 0;
};

// A SimulatedController (or anything with its on_frame/advance/time_s/last_result) as a FrameServer.
template <class Controller>
class ControllerFrameServer final : public FrameServer {
 public:
  explicit ControllerFrameServer(Controller& c) : c_(c) {}
  std::optional<focrt::can::Frame> on_frame(const focrt::can::Frame& frame) override {
    return c_.on_frame(frame);
  }
  void advance(double seconds) override { c_.advance(seconds); }
  [[nodiscard]] double time_s() const override { return c_.time_s(); }
  [[nodiscard]] std::string refusal() const override {
    const auto& r = c_.last_result();
    if (!r.addressed || r.parse.ok()) return {};
    return std::string(protocol::to_string(r.parse.error)) + " at byte " + std::to_string(r.parse.offset);
  }

 private:
  Controller& c_;
};

enum class Pace : std::uint8_t {
  kScript,    // simulated time advances by dt per frame line (or by candump timestamps) and by `wait`
  kRealtime,  // the caller keeps simulated time at wall time; `wait` is refused
};

struct LineSessionOptions {
  double dt_s = 0.001;      // script: simulated seconds after each frame line
  bool log_timing = false;  // script: advance by the candump timestamps instead of dt
};

class LineSession {
 public:
  // `log` receives one line per refusal ("focrt-fw-sim: line N: FIELD: DETAIL") and per frame the
  // controller did not apply.
  LineSession(FrameServer& server, Pace pace, LineSessionOptions options, std::ostream& log);

  // One input line without its line ending; the answer lines (without endings) are appended to `out`.
  void handle(std::string_view text, std::vector<std::string>& out);
  // A line longer than the session reads (its start was dropped): answered ERR and counted.
  void handle_overlong(std::vector<std::string>& out);

  [[nodiscard]] std::size_t lines() const { return lines_; }
  [[nodiscard]] std::size_t refused() const { return refused_; }
  // Frames that reached the controller, were addressed to it and were malformed (not applied, not answered).
  [[nodiscard]] std::size_t frames_not_applied() const { return frames_not_applied_; }
  [[nodiscard]] std::size_t frames() const { return frames_; }
  [[nodiscard]] const FdcanusbAdapter& adapter() const { return adapter_; }

 private:
  void report(std::string_view field, std::string_view detail);
  std::optional<focrt::can::Frame> serve(const focrt::can::Frame& frame);

  FrameServer& server_;
  Pace pace_;
  LineSessionOptions options_;
  std::ostream& log_;
  FdcanusbAdapter adapter_;
  std::optional<std::int64_t> t0_us_;    // first candump timestamp (the simulated clock's origin)
  std::optional<std::int64_t> last_us_;  // previous candump timestamp
  std::size_t lines_ = 0;
  std::size_t refused_ = 0;
  std::size_t frames_not_applied_ = 0;
  std::size_t frames_ = 0;
};

// Script mode: every line of `in`, answers to `out` one per line ('\n'). Returns 0 when every line was
// accepted, 1 otherwise (the refusals named on `log`, then their count).
int run_script(FrameServer& server, const LineSessionOptions& options, std::istream& in, std::ostream& out,
               std::ostream& log);

struct RealtimeOptions {
  int in_fd = 0;
  int out_fd = 1;
  std::string_view eol = "\n";              // "\r\n" on a pseudo-terminal, as the fdcanusb writes
  double duration_s = 0.0;                  // 0: until *stop
  const std::atomic<bool>* stop = nullptr;  // set by the caller's SIGINT/SIGTERM handler
  bool end_at_eof = true;                   // a terminal's Ctrl-D ends; a pty serves until stopped
  std::string_view name = "focrt-fw-sim";   // prefix of the log lines
  double boot_s = 0.05;                     // simulated seconds run before the first line is served
};

// Real-time line mode on file descriptors: the controller first runs boot_s, then simulated time follows
// wall time (caught up before each line and every millisecond while waiting), each line answered at once.
// Output that cannot be written without blocking (no reader) is dropped and counted. Returns 0, or 1 when
// reading failed; the summary (lines, refusals, frames, simulated time) goes to `log` at the end.
int serve_realtime(FrameServer& server, const RealtimeOptions& options, std::ostream& log);

// A pseudo-terminal in raw mode (posix_openpt/grantpt/unlockpt). The slave end stays open here too, so a
// client may close and reopen it without the master seeing a hang-up.
class Pty {
 public:
  static Pty open();
  Pty(Pty&& o) noexcept;
  Pty& operator=(Pty&&) = delete;
  Pty(const Pty&) = delete;
  ~Pty();

  [[nodiscard]] bool ok() const { return master_ >= 0; }
  [[nodiscard]] int master() const { return master_; }
  [[nodiscard]] const std::string& path() const { return path_; }    // the slave, e.g. /dev/pts/3
  [[nodiscard]] const std::string& error() const { return error_; }  // why open() failed

 private:
  Pty() = default;
  int master_ = -1;
  int slave_ = -1;
  std::string path_;
  std::string error_;
};

}  // namespace focrt::fw::can::host
