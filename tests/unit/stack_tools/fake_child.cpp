// A stand-in for a focrt process in the Launch tests: it reports readiness the way the real processes do
// (rt::SystemdNotifier::ready(), i.e. READY=1 on NOTIFY_SOCKET) after a delay, or never, or exits early,
// and writes what it did with a monotonic timestamp to a shared journal so a test can check the order:
//   fake_child NAME JOURNAL [--ready-after MS | --never-ready] [--exit-after MS CODE]
// Journal lines: "<ns> <NAME> start", "<ns> <NAME> ready", "<ns> <NAME> sigterm". On SIGTERM it prints the
// exit line the RT processes print (loop_report.hpp) and exits 0.
#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "focrt/cli/option_parser.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/systemd_notify.hpp"

namespace {

volatile std::sig_atomic_t g_term = 0;
void on_term(int) {
  g_term = 1;
}

void journal(const char* path, const std::string& name, const char* what) {
  // One write per line with O_APPEND: lines of several children interleave whole.
  const std::string line = std::to_string(focrt::rt::now_ns()) + " " + name + " " + what + "\n";
  const int fd = ::open(path, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return;
  (void)!::write(fd, line.data(), line.size());
  ::close(fd);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args;
  std::uint64_t ready_after_ms = 0;
  bool never_ready = false;
  std::string exit_after;
  focrt::cli::OptionParser cli("fake_child", "  A stand-in for a focrt process in the Launch tests.");
  cli.synopsis({"NAME JOURNAL [--ready-after MS | --never-ready] [--exit-after MS CODE]"})
      .add_unsigned("--ready-after", "MS", &ready_after_ms, "report READY=1 after MS ms (default 0)")
      .add_flag("--never-ready", &never_ready, "never report READY=1")
      .add_string("--exit-after", "MS", &exit_after,
                  "exit after MS ms with the status CODE (the argument after)")
      .positionals(&args, "ARG", 2, 3);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string name = args[0];
  const char* journal_path = args[1].c_str();
  long exit_after_ms = -1;
  int exit_code = 0;
  if (!exit_after.empty() || args.size() == 3) {
    const auto ms = focrt::cli::to_unsigned(exit_after);
    const auto code = args.size() == 3 ? focrt::cli::to_unsigned(args[2]) : std::nullopt;
    if (!ms || !code || *code > 255) {
      std::fprintf(stderr, "fake_child: --exit-after needs MS CODE (whole numbers, CODE 0..255)\n");
      return 2;
    }
    exit_after_ms = static_cast<long>(*ms);
    exit_code = static_cast<int>(*code);
  }
  std::signal(SIGTERM, on_term);
  journal(journal_path, name, "start");
  const std::int64_t t0 = focrt::rt::now_ns();
  focrt::rt::SystemdNotifier notifier;
  bool ready = false;
  while (g_term == 0) {
    const std::int64_t ms = (focrt::rt::now_ns() - t0) / 1'000'000;
    if (!ready && !never_ready && ms >= static_cast<std::int64_t>(ready_after_ms)) {
      journal(journal_path, name, "ready");
      notifier.ready();
      ready = true;
    }
    if (exit_after_ms >= 0 && ms >= exit_after_ms) {
      journal(journal_path, name, "exit");
      return exit_code;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  journal(journal_path, name, "sigterm");
  std::printf(
      "%s: exit: cycles=1 overruns=0 missed_periods=0 deadline_misses=0 dropped=0 loop_allocations=0 "
      "realtime=0\n",
      name.c_str());
  return 0;
}
