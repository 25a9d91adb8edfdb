// focrt-fw-sim: simulated motor controllers — the SIL firmware with its CAN register server, console and
// simulated flash — driven by CAN frames.
//   Line mode (default; firmware/can/host line_session.hpp): one line at a time — the fdcanusb protocol
//   (`can send 8001 <hex> BF`, `can on`, `conf get can.bitrate`, optional ` *XX` checksums), candump log
//   or cansend frames, `wait SECONDS`, '#' comments — each answered as the fdcanusb answers it or in the
//   frame's own style. A script (FILE, or stdin that is not a terminal) advances simulated time by --dt per
//   frame line or by the candump timestamps (--timing log). A terminal on stdin, or --pty (a pseudo-terminal
//   whose path is printed, opened by a client as a USB fdcanusb), is served in real time until EOF
//   (terminal), SIGINT/SIGTERM or --duration. A bad line is answered ERR and counted; it never ends the
//   session. Bus mode (--bus NAME) or SocketCAN mode (--can IFACE): attaches to a libs/can SimBus or a
//   SocketCAN interface and serves frames for every --id given (one controller each, with its own flash),
//   either paced to wall time (--pace realtime) or advancing a fixed simulated time per received frame
//   (--pace lockstep:S). Frames for none of the ids are not received; replies go out on the same bus.
// Exit status: 0 on success, 1 when a script had refused lines (each named on stderr with its line and field)
// or the bus failed, 2 on usage.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <algorithm>
#include <memory>

#include "focrt/can/sim_bus.hpp"
#include "focrt/can/socket_can.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/fw/can/host/line_session.hpp"
#include "focrt/fw/can/host/simulated_controller.hpp"
#include "focrt/motor/presets.hpp"

namespace {

using Real = float;  // the firmware's scalar on the MCU
using Controller = focrt::fw::can::host::SimulatedController<Real>;
namespace host = focrt::fw::can::host;

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

struct Options {
  std::vector<int> ids;  // empty: id 1
  double dt_s = 0.001;
  bool log_timing = false;
  std::string motor = focrt::motor::kMotorPresets<Real>[0].name;
  double vbus_V = 24.0;
  double pwm_rate_Hz = 40000.0;  // the SIL's PWM/ISR rate (plant and servo alike)
  double time_scale = 1.0;       // realtime pace: simulated seconds per wall second
  std::string flash_file;
  std::string input = "-";
  bool pty = false;  // serve the line protocol on a new pseudo-terminal
  std::string bus;
  std::string can_iface;
  bool lockstep = false;
  double lockstep_s = 0.001;
  double duration_s = 0.0;  // bus mode: 0 = until SIGINT/SIGTERM
};

// The preset names, as --motor takes them: "a | b | c" or "a, b, c".
std::string preset_names(const char* separator) {
  std::string names;
  for (const auto& p : focrt::motor::kMotorPresets<Real>) {
    if (!names.empty()) names += separator;
    names += p.name;
  }
  return names;
}

// The option table: parses the command line and is the --help text.
focrt::cli::OptionParser option_parser(Options& o, std::vector<std::string>& inputs) {
  using focrt::cli::Range;
  focrt::cli::OptionParser p(
      "focrt-fw-sim",
      "  Simulated motor controllers (SIL firmware, register server, console, flash) driven\n"
      "  by CAN frames: lines from FILE or stdin, an fdcanusb pseudo-terminal, a SimBus or a\n"
      "  SocketCAN interface.");
  p.synopsis({"[options] [FILE|-]", "--pty [options]", "--bus NAME | --can IFACE [--id N]... [options]"})
      .positionals(&inputs, "FILE|-", 0, 1)
      .add_option("--id", "N", "an integer 1..126",
                  "controller CAN id, 1..126 (default 1); bus and SocketCAN modes take\n"
                  "several (one controller each, all on the one bus)",
                  [&o](const std::string& v) -> std::optional<std::string> {
                    const auto n = focrt::cli::to_unsigned(v);
                    if (!n || *n < 1 || *n > 126) return std::string();
                    const int id = static_cast<int>(*n);
                    if (std::find(o.ids.begin(), o.ids.end(), id) != o.ids.end())
                      return std::string("given twice (each controller needs its own id)");
                    o.ids.push_back(id);
                    return std::nullopt;
                  })
      .add_option("--motor", "NAME", "a motor preset (" + preset_names(", ") + ")",
                  "motor preset (default " + std::string(focrt::motor::kMotorPresets<Real>[0].name) + "):\n" +
                      preset_names(" | "),
                  [&o](const std::string& v) -> std::optional<std::string> {
                    if (focrt::motor::find_motor_preset<Real>(v.c_str()) == nullptr) return std::string();
                    o.motor = v;
                    return std::nullopt;
                  })
      .add_double("--vbus", "V", &o.vbus_V, "bus voltage (default 24)", Range::above(0.0))
      .add_double("--pwm-rate", "HZ", &o.pwm_rate_Hz,
                  "simulated PWM/ISR rate, 15000..60000 (default 40000): lower costs less\n"
                  "CPU per simulated second (servo.pwm_rate_hz's range)",
                  Range::between(15000.0, 60000.0))
      .add_double("--time-scale", "K", &o.time_scale,
                  "realtime pace: K simulated seconds per wall second, 0 < K <= 1 (default\n"
                  "1): slow motion for a machine that cannot simulate in real time",
                  Range::above_up_to(0.0, 1.0))
      .add_string("--flash", "FILE", &o.flash_file,
                  "load the simulated flash from FILE at boot, save it back at exit\n"
                  "(with several ids: FILE.N for id N)")
      .add_double("--dt", "S", &o.dt_s, "simulated seconds per frame line (default 0.001)",
                  Range::at_least(0.0))
      .add_option("--timing", "log|fixed", "one of log|fixed",
                  "log: advance by the candump timestamps instead of --dt (default fixed)",
                  [&o](const std::string& v) -> std::optional<std::string> {
                    if (v != "log" && v != "fixed") return std::string();
                    o.log_timing = v == "log";
                    return std::nullopt;
                  })
      .add_flag("--pty", &o.pty,
                "serve the fdcanusb line protocol on a new pseudo-terminal (its path is\n"
                "printed) in real time, until SIGINT/SIGTERM or --duration")
      .add_string("--bus", "NAME", &o.bus, "serve a SimBus instead of reading lines")
      .add_string("--can", "IFACE", &o.can_iface,
                  "serve a SocketCAN interface (CAN-FD, MTU 72) instead of reading lines")
      .add_option("--pace", "realtime|lockstep:S", "realtime or lockstep:S with S > 0",
                  "bus/SocketCAN mode: realtime (default): simulated time follows wall\n"
                  "time; lockstep:S: advance S simulated seconds per received frame",
                  [&o](const std::string& v) -> std::optional<std::string> {
                    if (v == "realtime") {
                      o.lockstep = false;
                      return std::nullopt;
                    }
                    if (v.rfind("lockstep:", 0) != 0) return std::string();
                    const auto n = focrt::cli::to_double(std::string_view(v).substr(9));
                    if (!n || !(*n > 0)) return std::string();
                    o.lockstep = true;
                    o.lockstep_s = *n;
                    return std::nullopt;
                  })
      .add_double("--duration", "S", &o.duration_s,
                  "stop after S wall seconds (default: at SIGINT/SIGTERM or EOF)", Range::above(0.0));
  return p;
}

// Parses argv; the exit status to return with when the program should not go on (0 after --help, 2 after a
// mistake, with the message and the usage on stderr).
std::optional<int> parse_args(int argc, char** argv, Options& o) {
  std::vector<std::string> inputs;
  focrt::cli::OptionParser p = option_parser(o, inputs);
  if (const auto exit_status = p.parse(argc, argv)) return exit_status;
  if (!inputs.empty()) o.input = inputs.front();
  auto refuse = [&p](const char* why) {
    std::fprintf(stderr, "focrt-fw-sim: %s\n%s", why, p.usage().c_str());
    return 2;
  };
  if (!o.bus.empty() && !o.can_iface.empty()) return refuse("--bus and --can exclude each other");
  if (o.pty && (!o.bus.empty() || !o.can_iface.empty() || o.input != "-"))
    return refuse("--pty serves lines on the pseudo-terminal (no --bus, --can or FILE)");
  if (o.ids.empty()) o.ids.push_back(1);
  if (o.ids.size() > 1 && o.bus.empty() && o.can_iface.empty())
    return refuse("several --id need --bus or --can (line mode drives one controller)");
  return std::nullopt;
}

std::vector<std::uint8_t> read_flash_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

bool write_flash_file(const std::string& path, std::span<const std::uint8_t> bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(f);
}

// Line mode: a script from FILE or a pipe, a terminal on stdin, or a pseudo-terminal (--pty).
int run_lines(Controller& c, const Options& o) {
  host::ControllerFrameServer<Controller> server(c);
  const bool terminal = !o.pty && o.input == "-" && ::isatty(STDIN_FILENO) == 1;
  if (!o.pty && !terminal) {
    const host::LineSessionOptions lo{o.dt_s, o.log_timing};
    if (o.input == "-") return host::run_script(server, lo, std::cin, std::cout, std::cerr);
    std::ifstream f(o.input);
    if (!f) {
      std::cerr << "focrt-fw-sim: cannot open " << o.input << "\n";
      return 2;
    }
    return host::run_script(server, lo, f, std::cout, std::cerr);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  host::RealtimeOptions ro;
  ro.duration_s = o.duration_s;
  ro.stop = &g_stop;
  if (terminal) {
    std::cerr << "focrt-fw-sim: id " << o.ids.front()
              << " on this terminal in real time: fdcanusb lines (can send 8001 <hex> BF), Ctrl-D ends\n";
    return host::serve_realtime(server, ro, std::cerr);
  }
  const auto pty = host::Pty::open();
  if (!pty.ok()) {
    std::cerr << "focrt-fw-sim: cannot create a pseudo-terminal: " << pty.error() << "\n";
    return 1;
  }
  ro.in_fd = pty.master();
  ro.out_fd = pty.master();
  ro.eol = "\r\n";
  ro.end_at_eof = false;
  std::cerr << "focrt-fw-sim: fdcanusb on " << pty.path() << " (id " << o.ids.front() << ")" << std::endl;
  return host::serve_realtime(server, ro, std::cerr);
}

// Serves every controller on `bus` until SIGINT/SIGTERM or --duration. Each received frame goes to every
// controller (each answers only its own id and broadcast); each reply goes back out on the bus. Realtime
// pace: every frame already queued is served before the next catch-up step, and a step is at most
// kMaxCatchUp_s of simulated time, so on a machine too slow for real time (an emulated guest) a reply
// waits for at most one step's work, not one step per frame queued ahead of it; while simulated time is
// behind wall time the receive does not wait either (it would only idle the controllers further behind).
constexpr double kMaxCatchUp_s = 0.001;

int serve_bus(focrt::can::Bus& bus, std::span<const std::unique_ptr<Controller>> controllers,
              const Options& o, const std::string& what) {
  // Frames for our ids and broadcast, either id format (the destination is the low 7 bits).
  std::vector<focrt::can::Filter> filters;
  for (const auto& c : controllers) filters.push_back({c->id(), 0x7f, false, false});
  filters.push_back({0x7f, 0x7f, false, false});
  if (bus.set_filters(filters) != focrt::can::Status::kOk) {
    std::cerr << "focrt-fw-sim: cannot set filters on " << what << "\n";
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::cerr << "focrt-fw-sim: id";
  for (const auto& c : controllers) std::cerr << " " << static_cast<int>(c->id());
  std::cerr << " serving " << what << " (" << (o.lockstep ? "lockstep" : "realtime") << ")\n";
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t frames = 0;
  std::uint64_t replies = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t not_applied = 0;  // malformed frames addressed to one of our controllers
  bool draining = false;          // the last receive returned a frame: serve the queue before advancing
  while (!g_stop.load()) {
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.duration_s > 0 && wall_s >= o.duration_s) break;
    bool behind = false;
    if (!o.lockstep && !draining) {
      // Catch up to wall time, at most kMaxCatchUp_s per pass so frames keep being served on a machine
      // too slow for real time (simulated time then falls behind wall time; the summary shows by how much).
      const double target_s = wall_s * o.time_scale;
      for (const auto& c : controllers) c->advance(std::min(target_s - c->time_s(), kMaxCatchUp_s));
      behind = target_s - controllers.front()->time_s() > kMaxCatchUp_s;
    }
    focrt::can::Received rx;
    const auto st = bus.receive(rx, std::chrono::microseconds(draining || behind ? 0 : 500));
    draining = st == focrt::can::Status::kOk && !o.lockstep;
    if (st == focrt::can::Status::kTimeout) continue;
    if (st != focrt::can::Status::kOk) {
      std::cerr << "focrt-fw-sim: receive on " << what << " failed: " << focrt::can::to_string(st) << "\n";
      return 1;
    }
    if (rx.is_error) continue;
    ++frames;
    for (const auto& c : controllers) {
      const auto reply = c->on_frame(rx.frame);
      const auto& result = c->last_result();
      if (result.addressed && !result.parse.ok() && not_applied++ == 0) {
        std::cerr << "focrt-fw-sim: frame 0x" << std::hex << rx.frame.id << std::dec << " to id "
                  << static_cast<int>(c->id())
                  << " not applied: " << focrt::protocol::to_string(result.parse.error) << " at byte "
                  << result.parse.offset << " (further ones only counted)\n";
      }
      if (reply) {
        const auto s = bus.send(*reply);
        if (s == focrt::can::Status::kOk) {
          ++replies;
        } else if (send_failures++ == 0) {
          std::cerr << "focrt-fw-sim: reply from id " << static_cast<int>(c->id())
                    << " not sent: " << focrt::can::to_string(s) << " (further failures only counted)\n";
        }
      }
    }
    if (o.lockstep) {
      for (const auto& c : controllers) c->advance(o.lockstep_s);
    }
  }
  std::cerr << "focrt-fw-sim: " << frames << " frames, " << replies << " replies";
  if (send_failures > 0) std::cerr << ", " << send_failures << " replies not sent";
  if (not_applied > 0) std::cerr << ", " << not_applied << " malformed frames not applied";
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << ", simulated " << controllers.front()->time_s() << " s in " << wall_s << " s\n";
  return 0;
}

int run_bus(std::span<const std::unique_ptr<Controller>> controllers, const Options& o) {
  auto opened = focrt::can::SimBus::open(o.bus);
  if (!opened.bus) {
    std::cerr << "focrt-fw-sim: cannot open SimBus '" << o.bus << "': " << opened.error << "\n";
    return 1;
  }
  return serve_bus(*opened.bus, controllers, o, "SimBus '" + o.bus + "'");
}

int run_socketcan(std::span<const std::unique_ptr<Controller>> controllers, const Options& o) {
  focrt::can::SocketCanConfig cfg;
  cfg.interface = o.can_iface;
  auto opened = focrt::can::SocketCan::open(cfg);
  if (!opened.bus) {
    std::cerr << "focrt-fw-sim: cannot open SocketCAN interface '" << o.can_iface << "': " << opened.error
              << "\n";
    return 1;
  }
  return serve_bus(*opened.bus, controllers, o, "SocketCAN '" + o.can_iface + "'");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const auto exit_status = parse_args(argc, argv, o)) return *exit_status;
  const focrt::motor::MotorPreset<Real>* preset = focrt::motor::find_motor_preset<Real>(o.motor.c_str());
  const focrt::motor::MotorParams<Real> motor = preset->make();
  // One controller per id, each with its own flash (FILE, or FILE.N for id N when there are several).
  std::vector<std::unique_ptr<Controller>> controllers;
  std::vector<std::string> flash_files;
  for (const int id : o.ids) {
    auto cfg = host::controller_config_for<Real>(static_cast<std::uint8_t>(id), motor,
                                                 static_cast<Real>(o.pwm_rate_Hz));
    cfg.sil.vbus_V = static_cast<Real>(o.vbus_V);
    std::string flash_file = o.flash_file;
    if (!flash_file.empty() && o.ids.size() > 1) flash_file += "." + std::to_string(id);
    std::vector<std::uint8_t> flash;
    if (!flash_file.empty()) {
      flash = read_flash_file(flash_file);
      if (!flash.empty()) cfg.flash_image = std::span<const std::uint8_t>(flash);
    }
    controllers.push_back(std::make_unique<Controller>(cfg));
    if (!flash.empty() && controllers.back()->boot_load() != focrt::fw::can::FlashLoad::kOk) {
      std::cerr << "focrt-fw-sim: flash image in " << flash_file << " not used ("
                << focrt::fw::can::to_string(controllers.back()->boot_load()) << "), booted with defaults\n";
    }
    flash_files.push_back(flash_file);
  }
  Controller& c = *controllers.front();
  int rc = 0;
  if (!o.bus.empty()) {
    rc = run_bus(controllers, o);
  } else if (!o.can_iface.empty()) {
    rc = run_socketcan(controllers, o);
  } else {
    rc = run_lines(c, o);
    if (rc == 2) return 2;
  }
  std::cout.flush();
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    if (!flash_files[i].empty() && !write_flash_file(flash_files[i], controllers[i]->flash_bytes())) {
      std::cerr << "focrt-fw-sim: cannot write " << flash_files[i] << "\n";
      rc = 1;
    }
  }
  return rc;
}
