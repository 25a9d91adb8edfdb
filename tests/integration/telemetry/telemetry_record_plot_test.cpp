// focrt record in its own process captures every sample the bridge publishes, and focrt plot turns the
// file into the three images (joint tracking, currents, latency). Set FOCRT_KEEP_PLOTS=1 to keep the
// images (printed paths) for looking at them.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "focrt/rt/clock.hpp"
#include "focrt/telemetry/bridge.hpp"
#include "focrt/telemetry/record_file.hpp"
#include "focrt/telemetry/tools.hpp"

extern char** environ;

namespace ft = focrt::telemetry;
namespace fi = focrt::interfaces;

namespace {

constexpr std::uint32_t kDomain = 52;
constexpr int kMotors = 4;
constexpr int kSamples = 2000;  // 2 s at 1 kHz

using focrt::rt::now_ns;

bool is_png(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  return f && sig[0] == '\x89' && sig[1] == 'P' && sig[2] == 'N' && sig[3] == 'G';
}

std::uintmax_t file_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  return f ? static_cast<std::uintmax_t>(f.tellg()) : 0;
}

}  // namespace

TEST(TelemetryRecordPlot, RecorderCapturesEveryPublishedSampleAndPlotWritesThreeImages) {
  const std::string robot = "recplot" + std::to_string(getpid());
  ft::BridgeConfig c;
  c.robot = robot;
  c.dds.domain_id = kDomain;
  c.motor_states_hz = 1000.0;
  c.motor_commands_hz = 1000.0;
  c.supervisor_status_hz = 10.0;
  for (int i = 0; i < kMotors; ++i) {
    c.joints.push_back({"joint" + std::to_string(i + 1), static_cast<std::uint8_t>(i + 1)});
  }
  std::string error;
  auto bridge = ft::Bridge::create(c, &error);
  ASSERT_NE(bridge, nullptr) << error;

  const std::string file = "/tmp/focrt_recplot_" + std::to_string(getpid()) + ".csv";
  const std::string log = file + ".log";
  std::vector<std::string> args{FOCRT_RECORD_BINARY,     file,         "--robot", robot, "--domain",
                                std::to_string(kDomain), "--duration", "12"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  for (int i = 0; i < 5000 && (bridge->subscribers(ft::TopicKind::kMotorStates) == 0 ||
                               bridge->subscribers(ft::TopicKind::kMotorCommands) == 0);
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(bridge->subscribers(ft::TopicKind::kMotorStates), 1u);

  // A leg-like motion: each motor follows a 0.5 Hz sine command with a small lag and tracking error.
  std::int64_t t = now_ns();
  const std::int64_t t0 = t;
  for (int k = 1; k <= kSamples; ++k) {
    t += 1'000'000;
    timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const double s = static_cast<double>(t - t0) * 1e-9;
    fi::MotorStates ms;
    fi::MotorCommands mc;
    ms.motor_count = kMotors;
    mc.motor_count = kMotors;
    ms.seq = mc.seq = mc.source_seq = static_cast<std::uint64_t>(k);
    ms.sample_time_ns = t;
    mc.source_sample_time_ns = t;
    for (int i = 0; i < kMotors; ++i) {
      const double w = 2.0 * std::numbers::pi * 0.5;
      const double phase = 0.4 * i;
      const double cmd = 0.5 * std::sin(w * s + phase);
      auto& m = ms.motors[static_cast<std::size_t>(i)];
      m.id = static_cast<std::uint8_t>(i + 1);
      m.mode = fi::MotorMode::kPosition;
      m.position_rad = 0.5 * 0.95 * std::sin(w * s + phase - 0.08);
      m.velocity_rad_s = 0.5 * 0.95 * w * std::cos(w * s + phase - 0.08);
      m.q_current_A = 4.0 * (cmd - m.position_rad) * 10.0 + 0.3 * std::sin(w * 7.0 * s);
      m.d_current_A = 0.05 * std::cos(w * 3.0 * s);
      m.torque_Nm = 0.1 * m.q_current_A;
      m.voltage_V = 24.0;
      auto& mcm = mc.motors[static_cast<std::size_t>(i)];
      mcm.id = m.id;
      mcm.mode = fi::MotorMode::kPosition;
      mcm.position_rad = cmd;
    }
    ms.publish_time_ns = now_ns();
    bridge->on_motor_states(ms, now_ns());
    mc.publish_time_ns = now_ns();
    bridge->on_motor_commands(mc, now_ns());
    if (k % 100 == 0) {
      fi::SupervisorStatus st;
      st.seq = static_cast<std::uint64_t>(k / 100);
      st.state = fi::SupervisorState::kRunning;
      st.publish_time_ns = now_ns();
      bridge->on_supervisor_status(st, now_ns());
    }
  }
  ASSERT_EQ(bridge->counters().motor_states.published, static_cast<std::uint64_t>(kSamples));
  ASSERT_EQ(bridge->counters().motor_commands.published, static_cast<std::uint64_t>(kSamples))
      << "decimated " << bridge->counters().motor_commands.decimated << " write failures "
      << bridge->counters().motor_commands.write_failures;
  // Let the last samples arrive, then stop the recorder as a user would (Ctrl-C).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "recorder exit status " << status;

  auto rec = ft::read_recording(file, &error);
  ASSERT_TRUE(rec.has_value()) << error;
  EXPECT_EQ(rec->header.robot, robot);
  ASSERT_EQ(rec->motor_states.size(), static_cast<std::size_t>(kSamples * kMotors));
  std::set<std::uint64_t> seqs;
  for (const auto& r : rec->motor_states) seqs.insert(r.seq);
  EXPECT_EQ(seqs.size(), static_cast<std::size_t>(kSamples));
  EXPECT_EQ(*seqs.begin(), 1u);
  EXPECT_EQ(*seqs.rbegin(), static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(rec->motor_commands.size(), static_cast<std::size_t>(kSamples * kMotors));
  EXPECT_EQ(rec->supervisor_status.size(), static_cast<std::size_t>(kSamples / 100));
  for (const auto& r : rec->motor_states) {
    EXPECT_GE(r.recv_ns, r.dds_publish_time_ns);  // the recorder received after the bridge wrote
  }

  ft::PlotOptions po;
  po.path = file;
  po.output_prefix = file.substr(0, file.size() - 4);
  std::vector<std::string> images;
  ASSERT_EQ(ft::run_plot(po, &images), 0);
  ASSERT_EQ(images.size(), 3u);
  for (const auto& img : images) {
    EXPECT_TRUE(is_png(img)) << img;
    EXPECT_GT(file_size(img), 10'000u) << img;  // a drawn plot, not an empty canvas
  }
  const bool keep = std::getenv("FOCRT_KEEP_PLOTS") != nullptr;
  if (keep) {
    for (const auto& img : images) std::printf("[ info ] kept %s\n", img.c_str());
    std::printf("[ info ] kept %s\n", file.c_str());
  } else {
    for (const auto& img : images) std::remove(img.c_str());
    std::remove(file.c_str());
  }
  std::remove(log.c_str());
}
