#include "focrt/fw/can/host/line_session.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <ostream>
#include <thread>

#include "focrt/fw/can/host/frame_text.hpp"

namespace focrt::fw::can::host {

namespace {

// Longest line read in real time; the fdcanusb's own buffers are smaller (a 64-byte frame with flags and a
// checksum is about 150 characters).
constexpr std::size_t kMaxLine = 1024;
constexpr double kMaxCatchUp_s = 0.005;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string_view first_token(std::string_view s) {
  std::size_t n = 0;
  while (n < s.size() && !std::isspace(static_cast<unsigned char>(s[n]))) ++n;
  return s.substr(0, n);
}

}  // namespace

LineSession::LineSession(FrameServer& server, Pace pace, LineSessionOptions options, std::ostream& log)
    : server_(server), pace_(pace), options_(options), log_(log) {}

void LineSession::report(std::string_view field, std::string_view detail) {
  ++refused_;
  log_ << "focrt-fw-sim: line " << lines_ << ": " << field << ": " << detail << "\n";
}

std::optional<focrt::can::Frame> LineSession::serve(const focrt::can::Frame& frame) {
  ++frames_;
  auto reply = server_.on_frame(frame);
  const std::string why = server_.refusal();
  if (!why.empty()) {
    ++frames_not_applied_;
    log_ << "focrt-fw-sim: line " << lines_ << ": frame not applied: " << why << "\n";
  }
  return reply;
}

void LineSession::handle_overlong(std::vector<std::string>& out) {
  ++lines_;
  const auto o = adapter_.refuse(out, {"line too long", "command", "more than 1024 characters"});
  report(o.fault.field, o.fault.detail);
}

void LineSession::handle(std::string_view text, std::vector<std::string>& out) {
  ++lines_;
  const std::string_view t = trim(text);
  if (t.empty() || t.front() == '#') return;
  const std::string_view first = first_token(t);
  const bool candump = t.front() == '(';
  const bool cansend = !candump && first.size() == t.size() && t.find('#') != std::string_view::npos;
  const bool wait = first == "wait" && pace_ == Pace::kScript;

  if (!candump && !cansend && !wait) {
    // The fdcanusb protocol (and its answer to anything it does not know).
    // The adapter gets the line as written: a checksum covers its leading spaces too.
    const auto o = adapter_.handle(
        text, [this](const focrt::can::Frame& f) { return serve(f); }, out);
    if (o.refused) report(o.fault.field, o.fault.detail);
    if (o.sent && pace_ == Pace::kScript) server_.advance(options_.dt_s);
    return;
  }

  const LineParse p = parse_input_line(t, lines_);
  if (!p.line) {
    report(p.error.field, p.error.message);
    return;
  }
  const InputLine& l = *p.line;
  if (l.kind == InputLine::Kind::kWait) {
    server_.advance(l.wait_s);
    return;
  }
  if (l.kind != InputLine::Kind::kFrame) return;
  const bool by_log = l.style == LineStyle::kCandump && options_.log_timing && pace_ == Pace::kScript;
  if (l.style == LineStyle::kCandump) {
    if (!t0_us_) t0_us_ = l.time_us;
    if (by_log) {
      if (last_us_ && l.time_us < *last_us_) {
        report("timestamp", "earlier than the previous line");
        return;
      }
      if (last_us_) server_.advance(static_cast<double>(l.time_us - *last_us_) * 1e-6);
      last_us_ = l.time_us;
    }
  }
  if (const auto reply = serve(l.frame)) {
    const std::int64_t now_us =
        by_log ? l.time_us : t0_us_.value_or(0) + std::llround(server_.time_s() * 1e6);
    out.push_back(format_frame_line(l.style, *reply, now_us, l.interface.empty() ? "can0" : l.interface));
  }
  if (!by_log && pace_ == Pace::kScript) server_.advance(options_.dt_s);
}

int run_script(FrameServer& server, const LineSessionOptions& options, std::istream& in, std::ostream& out,
               std::ostream& log) {
  LineSession s(server, Pace::kScript, options, log);
  std::vector<std::string> answers;
  for (std::string text; std::getline(in, text);) {
    answers.clear();
    s.handle(text, answers);
    for (const auto& a : answers) out << a << "\n";
  }
  out.flush();
  if (s.frames_not_applied() > 0) {
    // As on the wire: the controller ignored those frames (each one is named above), and the script goes on.
    log << "focrt-fw-sim: " << s.frames_not_applied() << " of " << s.frames() << " frames not applied\n";
  }
  if (s.refused() == 0) return 0;
  log << "focrt-fw-sim: " << s.refused() << " of " << s.lines() << " lines refused\n";
  return 1;
}

int serve_realtime(FrameServer& server, const RealtimeOptions& options, std::ostream& log) {
  LineSession s(server, Pace::kRealtime, {}, log);
  const auto start = std::chrono::steady_clock::now();
  auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // The controller has been running for boot_s when the first line is served, as a real one has long
  // before a client opens its port; from then on simulated time follows wall time, at most kMaxCatchUp_s
  // per step so lines keep being answered on a machine too slow for real time.
  const double sim0_s = server.time_s() + options.boot_s;
  server.advance(options.boot_s);
  auto catch_up = [&] {
    const double behind = sim0_s + wall_s() - server.time_s();
    if (behind > 0) server.advance(std::min(behind, kMaxCatchUp_s));
  };
  std::uint64_t dropped_lines = 0;
  auto write_line = [&](const std::string& line) {
    const std::string text = line + std::string(options.eol);
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(options.out_fd, text.data() + done, text.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        ++dropped_lines;  // nobody reads (EAGAIN) or the reader is gone
        return;
      }
    }
  };

  std::string pending;
  bool overlong = false;
  std::vector<std::string> answers;
  char buf[4096];
  int rc = 0;
  auto idle = [] { std::this_thread::sleep_for(std::chrono::milliseconds(10)); };
  while (options.stop == nullptr || !options.stop->load()) {
    if (options.duration_s > 0 && wall_s() >= options.duration_s) break;
    catch_up();
    pollfd p{options.in_fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 1);
    if (r <= 0) continue;  // the millisecond passed, or a signal
    if ((p.revents & POLLIN) == 0) {
      if (options.end_at_eof) break;  // hang-up of a terminal
      idle();
      continue;
    }
    const ssize_t n = ::read(options.in_fd, buf, sizeof buf);
    if (n == 0) {
      if (options.end_at_eof) break;
      idle();
      continue;
    }
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      if (errno == EIO && !options.end_at_eof) {  // a pty whose client went away
        idle();
        continue;
      }
      log << options.name << ": read failed: " << std::strerror(errno) << "\n";
      rc = 1;
      break;
    }
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buf[i];
      if (c != '\n' && c != '\r') {
        if (pending.size() < kMaxLine) {
          pending += c;
        } else {
          overlong = true;
        }
        continue;
      }
      if (pending.empty() && !overlong) continue;  // the second half of "\r\n", or an empty line
      catch_up();
      answers.clear();
      if (overlong) {
        s.handle_overlong(answers);
      } else {
        s.handle(pending, answers);
      }
      for (const auto& a : answers) write_line(a);
      pending.clear();
      overlong = false;
    }
  }
  catch_up();
  log << options.name << ": " << s.lines() << " lines, " << s.refused() << " answered ERR or refused, "
      << s.frames() << " frames, " << s.frames_not_applied() << " not applied, simulated " << server.time_s()
      << " s";
  if (dropped_lines > 0) log << ", " << dropped_lines << " answer lines dropped (no reader)";
  log << "\n";
  return rc;
}

Pty Pty::open() {
  Pty p;
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (m < 0) {
    p.error_ = std::string("posix_openpt: ") + std::strerror(errno);
    return p;
  }
  if (::grantpt(m) != 0 || ::unlockpt(m) != 0) {
    p.error_ = std::string("grantpt/unlockpt: ") + std::strerror(errno);
    ::close(m);
    return p;
  }
  char name[128] = {};
  if (::ptsname_r(m, name, sizeof name) != 0) {
    p.error_ = std::string("ptsname: ") + std::strerror(errno);
    ::close(m);
    return p;
  }
  const int s = ::open(name, O_RDWR | O_NOCTTY);
  if (s < 0) {
    p.error_ = std::string("open ") + name + ": " + std::strerror(errno);
    ::close(m);
    return p;
  }
  termios t{};
  if (::tcgetattr(s, &t) == 0) {
    ::cfmakeraw(&t);  // no echo, no line editing, no CR/LF translation: bytes as the client writes them
    ::tcsetattr(s, TCSANOW, &t);
  }
  const int flags = ::fcntl(m, F_GETFL);
  ::fcntl(m, F_SETFL, flags | O_NONBLOCK);
  p.master_ = m;
  p.slave_ = s;
  p.path_ = name;
  return p;
}

Pty::Pty(Pty&& o) noexcept
    : master_(o.master_), slave_(o.slave_), path_(std::move(o.path_)), error_(std::move(o.error_)) {
  o.master_ = -1;
  o.slave_ = -1;
}

Pty::~Pty() {
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

}  // namespace focrt::fw::can::host
