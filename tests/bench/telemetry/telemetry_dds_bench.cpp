// Telemetry DDS figures (./dev bench): the focrt Bridge publishing 12-motor MotorStates (plus the ROS 2
// JointState it derives) over the loopback Cyclone configuration to a subscriber in another process (this
// binary re-executed with --subscriber), with the documented QoS (reliable, keep-last 1000):
//   1. publish-to-receive latency p50/p99/p99.9/max at 1 kHz (dds_publish_time_ns → the subscriber's take,
//      both CLOCK_MONOTONIC on this host), and samples lost;
//   2. the bridge's cost per sample (convert + both writes) and the publishing process's CPU share
//      (getrusage, all threads incl. Cyclone's, over wall time) at 1 kHz;
//   3. the highest motor-state rate sustained without a lost sample (1 s per step, rising rates).
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "focrt/cli/option_parser.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/telemetry/bridge.hpp"
#include "focrt/telemetry/endpoint.hpp"

extern char** environ;

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

constexpr std::uint32_t kDomain = 60;
constexpr int kMotors = 12;

using focrt::rt::now_ns;

// At 1 kHz: clock_nanosleep, as the real bridge would idle (so the CPU figure is the bridge's own). Above
// 2 kHz: sleep most of the way and spin the rest, since clock_nanosleep alone overshoots by tens of us on
// this VM and would cap the rate sweep below what DDS can do.
void wait_until(std::int64_t t, bool spin) {
  const std::int64_t slack = spin ? 200'000 : 0;
  const std::int64_t now = now_ns();
  if (t - now > slack) {
    const std::int64_t s = t - slack;
    timespec ts{static_cast<time_t>(s / 1'000'000'000), static_cast<long>(s % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  while (spin && now_ns() < t) {
  }
}

double pct(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(q * static_cast<double>(v.size()));
  return static_cast<double>(v[std::min(v.size() - 1, rank)]) * 1e-3;
}

// ---- subscriber process
int subscriber(const std::string& robot, std::uint64_t count, const std::string& latency_file) {
  ft::DdsConfig c;
  c.domain_id = kDomain;
  std::string error;
  auto p = ft::Participant::create(c, &error);
  if (!p) return 3;
  auto r =
      ft::Reader<focrt_msg_MotorStates>::create(*p, ft::dds_topic_name(ft::TopicKind::kMotorStates, robot),
                                                ft::qos_for(ft::TopicKind::kMotorStates), &error);
  if (!r) return 3;
  for (int i = 0; i < 20000; ++i) {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(r->handle(), &st) >= 0 && st.current_count > 0) break;
    dds_sleepfor(DDS_MSECS(1));
  }
  std::printf("MATCHED\n");
  std::fflush(stdout);
  std::vector<std::int64_t> lat;
  lat.reserve(count);
  std::uint64_t received = 0, last = 0, gaps = 0;
  const std::int64_t deadline = now_ns() + 30'000'000'000LL;
  while (received < count && now_ns() < deadline) {
    if (r->wait(DDS_MSECS(100)) != ft::Status::kOk) continue;
    r->take_each([&](const focrt_msg_MotorStates& s, const dds_sample_info_t&) {
      lat.push_back(now_ns() - s.dds_publish_time_ns);
      if (received > 0 && s.seq > last + 1) gaps += s.seq - last - 1;
      last = s.seq;
      ++received;
    });
  }
  if (!latency_file.empty()) {
    if (std::FILE* f = std::fopen(latency_file.c_str(), "w")) {
      for (std::int64_t v : lat) std::fprintf(f, "%" PRId64 "\n", v);
      std::fclose(f);
    }
  }
  std::printf("RESULT %" PRIu64 " %" PRIu64 "\n", received, gaps + (count > received ? count - received : 0));
  std::fflush(stdout);
  return 0;
}

// ---- publisher side
struct Sub {
  pid_t pid = -1;
  std::FILE* out = nullptr;
};

Sub spawn_subscriber(const char* self, const std::string& robot, std::uint64_t count,
                     const std::string& lat_file) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  std::vector<std::string> args{self, "--subscriber", robot, std::to_string(count),
                                lat_file.empty() ? "-" : lat_file};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Sub s;
  if (posix_spawn(&s.pid, self, &fa, nullptr, argv.data(), environ) != 0) s.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  s.out = fdopen(fds[0], "r");
  return s;
}

bool read_line_starting(std::FILE* f, const char* prefix, char* line, std::size_t n) {
  while (std::fgets(line, static_cast<int>(n), f) != nullptr) {
    if (std::strncmp(line, prefix, std::strlen(prefix)) == 0) return true;
  }
  return false;
}

struct RunResult {
  bool ok = false;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  double achieved_hz = 0.0;
  double cpu_share = 0.0;
  std::vector<std::int64_t> bridge_cost_ns;
};

RunResult run(const char* self, double rate_hz, std::uint64_t count, const std::string& lat_file, int tag) {
  RunResult res;
  const std::string robot = "bench" + std::to_string(getpid()) + "_" + std::to_string(tag);
  ft::BridgeConfig c;
  c.robot = robot;
  c.dds.domain_id = kDomain;
  c.motor_states_hz = rate_hz;
  c.joint_states_hz = rate_hz;
  for (int i = 0; i < kMotors; ++i) {
    c.joints.push_back({"joint_" + std::to_string(i + 1), static_cast<std::uint8_t>(i + 1)});
  }
  std::string error;
  auto bridge = ft::Bridge::create(c, &error);
  if (!bridge) {
    std::fprintf(stderr, "bench: %s\n", error.c_str());
    return res;
  }
  Sub sub = spawn_subscriber(self, robot, count, lat_file);
  if (sub.pid < 0 || sub.out == nullptr) return res;
  char line[256];
  if (!read_line_starting(sub.out, "MATCHED", line, sizeof line)) return res;
  for (int i = 0; i < 5000 && bridge->subscribers(ft::TopicKind::kMotorStates) == 0; ++i)
    dds_sleepfor(DDS_MSECS(1));
  dds_sleepfor(DDS_MSECS(200));  // let discovery of the reverse direction (acks) settle

  fi::MotorStates s;
  s.motor_count = kMotors;
  for (int i = 0; i < kMotors; ++i)
    s.motors[static_cast<std::size_t>(i)].id = static_cast<std::uint8_t>(i + 1);
  res.bridge_cost_ns.reserve(count);
  const auto period = static_cast<std::int64_t>(1e9 / rate_hz);
  rusage ru0{}, ru1{};
  getrusage(RUSAGE_SELF, &ru0);
  const std::int64_t start = now_ns();
  std::int64_t t = start;
  for (std::uint64_t k = 1; k <= count; ++k) {
    t += period;
    wait_until(t, rate_hz > 2000.0);
    s.seq = k;
    s.sample_time_ns = t;
    for (int i = 0; i < kMotors; ++i)
      s.motors[static_cast<std::size_t>(i)].position_rad = 1e-3 * static_cast<double>(k);
    s.publish_time_ns = now_ns();
    const std::int64_t t0 = now_ns();
    bridge->on_motor_states(s, t0);
    res.bridge_cost_ns.push_back(now_ns() - t0);
  }
  const std::int64_t wall = now_ns() - start;
  getrusage(RUSAGE_SELF, &ru1);
  auto us = [](const timeval& tv) {
    return static_cast<double>(tv.tv_sec) * 1e6 + static_cast<double>(tv.tv_usec);
  };
  const double cpu_us = us(ru1.ru_utime) - us(ru0.ru_utime) + us(ru1.ru_stime) - us(ru0.ru_stime);
  res.cpu_share = cpu_us / (static_cast<double>(wall) * 1e-3);
  res.achieved_hz = static_cast<double>(count) / (static_cast<double>(wall) * 1e-9);
  if (read_line_starting(sub.out, "RESULT", line, sizeof line)) {
    unsigned long long rcv = 0, lost = 0;
    if (std::sscanf(line, "RESULT %llu %llu", &rcv, &lost) == 2) {
      res.received = rcv;
      res.lost = lost;
      res.ok = true;
    }
  }
  std::fclose(sub.out);
  int status = 0;
  waitpid(sub.pid, &status, 0);
  res.ok = res.ok && bridge->counters().motor_states.write_failures == 0;
  return res;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sub_robot;
  std::vector<std::string> sub_args;
  focrt::cli::OptionParser cli(
      "bench_telemetry_dds",
      "  Telemetry over Cyclone DDS loopback: the focrt Bridge to a subscriber in another\n"
      "  process.");
  cli.synopsis({"", "--subscriber ROBOT COUNT LATENCY_FILE|-   (internal: the subscriber process)"})
      .add_string("--subscriber", "ROBOT", &sub_robot, "internal: be the subscriber of ROBOT's motor states")
      .positionals(&sub_args, "ARG", 0, 2);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  if (!sub_robot.empty() || !sub_args.empty()) {
    const auto count = sub_args.size() == 2 ? focrt::cli::to_unsigned(sub_args[0]) : std::nullopt;
    if (sub_robot.empty() || !count) {
      std::fprintf(stderr, "bench_telemetry_dds: expected --subscriber ROBOT COUNT LATENCY_FILE|-\n");
      return 2;
    }
    return subscriber(sub_robot, *count, sub_args[1] == "-" ? "" : sub_args[1]);
  }
  std::printf(
      "telemetry DDS (Cyclone DDS loopback, %d motors, focrt Bridge -> subscriber in another process, "
      "reliable keep-last %d)\n",
      kMotors, ft::kDefaultStateDepth);
  const std::string lat_file = "/tmp/focrt_bench_telemetry_" + std::to_string(getpid()) + ".lat";
  constexpr std::uint64_t kLatencySamples = 5000;
  RunResult r = run(argv[0], 1000.0, kLatencySamples, lat_file, 0);
  std::vector<std::int64_t> lat;
  if (std::FILE* f = std::fopen(lat_file.c_str(), "r")) {
    long long v = 0;
    while (std::fscanf(f, "%lld", &v) == 1) lat.push_back(v);
    std::fclose(f);
  }
  std::remove(lat_file.c_str());
  if (!r.ok) {
    std::printf("  latency run failed\n");
    return 1;
  }
  std::printf(
      "  publish->receive latency at 1 kHz (%zu samples): p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f "
      "us"
      "  lost %" PRIu64 "\n",
      lat.size(), pct(lat, 0.50), pct(lat, 0.99), pct(lat, 0.999), pct(lat, 1.0), r.lost);
  std::printf(
      "  bridge cost per sample (convert + motor_states + joint_states writes): p50 %.1f us  p99 %.1f us\n",
      pct(r.bridge_cost_ns, 0.50), pct(r.bridge_cost_ns, 0.99));
  std::printf("  publishing process CPU at 1 kHz: %.1f %% of one core (user+sys, all threads)\n",
              100.0 * r.cpu_share);

  double best = 0.0;
  int tag = 1;
  std::printf(
      "  rate sweep (1 s per step; passes with no lost sample and >= 95 %% of the rate achieved; the "
      "publisher\n"
      "  spin-waits above 2 kHz):\n");
  for (double rate : {1000.0, 2000.0, 5000.0, 10000.0, 20000.0, 30000.0, 40000.0}) {
    const auto n = static_cast<std::uint64_t>(rate);
    RunResult s = run(argv[0], rate, n, "", tag++);
    const bool pass = s.ok && s.lost == 0 && s.received == n && s.achieved_hz >= 0.95 * rate;
    std::printf("    %6.0f Hz: received %" PRIu64 "/%" PRIu64 "  lost %" PRIu64 "  achieved %.0f Hz  %s\n",
                rate, s.received, n, s.lost, s.achieved_hz, pass ? "ok" : "FAIL");
    if (!pass) break;
    best = rate;
  }
  std::printf("  highest 12-motor motor-state rate sustained without drops: %.0f Hz\n", best);
  return 0;
}
