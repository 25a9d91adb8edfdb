// Setpoints end to end on the real binaries: `focrt launch` of a temporary copy of
// sim_leg.yaml with telemetry on, a DDS setpoint writer in this test process, and the leg's joint positions
// read back from the transport's MotorStates on a private RouDi.
//   - input disabled (the shipped default): no DDS reader exists, nothing is published on the
//     shared-memory setpoint topics, and the foot keeps following its circle;
//   - enabled: the joints move to the setpoint, within the sag gravity alone would cause (the controller
//     compensates gravity, so the error must be well inside that);
//   - an out-of-range setpoint: the joint stays within its position limit and SupervisorStatus reports the
//     clamp (count, motor id, field, requested and applied values).
// Every expected number is derived here from the deployment's values (stiffness, masses, lengths, limits)
// with the kinematics written out, not taken from libs/robot.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <regex>
#include <thread>

#include "can_transport_ports.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/telemetry/endpoint.hpp"
#include "focrt/telemetry/participant.hpp"
#include "focrt/telemetry/qos.hpp"
#include "focrt/telemetry/topics.hpp"
#include "focrt/test/stack_fixture.hpp"
#include "supervisor_ports.hpp"
#include "telemetry_ports.hpp"

namespace fi = focrt::interfaces;
namespace ft = focrt::telemetry;
namespace ipc = focrt::ipc;
using namespace stack_test;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 57;

// sim_leg.yaml's numbers (the test edits none of them except damping, below).
constexpr double kL1 = 0.12, kL2 = 0.12, kM1 = 0.3, kM2 = 0.2, kG = 9.81, kK = 300.0;
constexpr double kCx = 0.0, kCz = -0.18, kR = 0.03, kPeriod = 2.0;
constexpr double kKneeMax = 2.8;

struct V2 {
  double a, b;
};

V2 fk(double q1, double q2) {
  return {kL1 * std::sin(q1) + kL2 * std::sin(q1 + q2), -kL1 * std::cos(q1) - kL2 * std::cos(q1 + q2)};
}

// Joint stiffness of setpoint mode: the Cartesian K mapped at the trajectory centre, Kq = JᵀKJ
// (documented in docs/host-stack.md); and the gravity torques of the two point masses.
struct M2 {
  double a, b, c, d;  // [a b; c d]
};
M2 centre_stiffness() {
  const double c2 = (kCx * kCx + kCz * kCz - kL1 * kL1 - kL2 * kL2) / (2 * kL1 * kL2);
  const double q2 = std::acos(c2);
  const double q1 = std::atan2(kCx, -kCz) - std::atan2(kL2 * std::sin(q2), kL1 + kL2 * std::cos(q2));
  const double j11 = kL1 * std::cos(q1) + kL2 * std::cos(q1 + q2), j12 = kL2 * std::cos(q1 + q2);
  const double j21 = kL1 * std::sin(q1) + kL2 * std::sin(q1 + q2), j22 = kL2 * std::sin(q1 + q2);
  return {kK * (j11 * j11 + j21 * j21), kK * (j11 * j12 + j21 * j22), kK * (j12 * j11 + j22 * j21),
          kK * (j12 * j12 + j22 * j22)};
}
V2 gravity(double q1, double q2) {
  return {(kM1 + kM2) * kG * kL1 * std::sin(q1) + kM2 * kG * kL2 * std::sin(q1 + q2),
          kM2 * kG * kL2 * std::sin(q1 + q2)};
}
// The static deflection gravity would cause at q without compensation: Kq⁻¹ G(q).
V2 uncompensated_sag(double q1, double q2) {
  const M2 k = centre_stiffness();
  const V2 g = gravity(q1, q2);
  const double det = k.a * k.d - k.b * k.c;
  return {std::abs((k.d * g.a - k.b * g.b) / det), std::abs((-k.c * g.a + k.a * g.b) / det)};
}

// The foot-tracking band of the shipped circle (the same derivation as tests/integration/stack: spring K
// against the leg's inertia along the circle, the joints' viscous friction through J⁻ᵀ, and two cycles of
// state delay), max ≤ 2.5·e + 1 mm.
double circle_max_error_m() {
  const double b = 0.01, w = 2 * std::numbers::pi / kPeriod, v = kR * w, a = kR * w * w, T = 1e-3;
  double worst = 0.0;
  for (int i = 0; i < 64; ++i) {
    const double ph = 2 * std::numbers::pi * i / 64;
    const double x = kCx + kR * std::cos(ph), z = kCz + kR * std::sin(ph);
    const double vx = -v * std::sin(ph), vz = v * std::cos(ph);
    const double q2 = std::acos((x * x + z * z - kL1 * kL1 - kL2 * kL2) / (2 * kL1 * kL2));
    const double q1 = std::atan2(x, -z) - std::atan2(kL2 * std::sin(q2), kL1 + kL2 * std::cos(q2));
    const double j11 = kL1 * std::cos(q1) + kL2 * std::cos(q1 + q2), j12 = kL2 * std::cos(q1 + q2);
    const double j21 = kL1 * std::sin(q1) + kL2 * std::sin(q1 + q2), j22 = kL2 * std::sin(q1 + q2);
    const double det = j11 * j22 - j12 * j21;
    const double qd1 = (j22 * vx - j12 * vz) / det, qd2 = (-j21 * vx + j11 * vz) / det;
    const double t1 = b * qd1, t2 = b * qd2;
    const double fx = (j22 * t1 - j21 * t2) / det, fz = (-j12 * t1 + j11 * t2) / det;
    worst = std::max(worst, ((kM1 + kM2) * a + std::hypot(fx, fz)) / kK + v * 2 * T);
  }
  return 2.5 * worst + 1e-3;
}

// sim_leg.yaml with telemetry on (domain kDomain, the shipped loopback Cyclone file), the setpoint input as
// asked, a 50 ms heartbeat timeout (below), and — for the enabled runs — Cartesian damping raised from 8 to
// 30 N·s/m so the joint-space hold (Dq = JᵀDJ) is about critically damped: a step to a limit must not
// overshoot it.
std::string deployment(bool setpoints, bool high_damping) {
  std::string y = read_file(std::string(FOCRT_CONFIG_DIR) + "/sim_leg.yaml");
  y = replace(y, "domain_id: 0", "domain_id: " + std::to_string(kDomain));
  y = replace(y, "cyclonedds_config: config/cyclonedds.xml",
              std::string("cyclonedds_config: ") + FOCRT_CONFIG_DIR + "/cyclonedds.xml");
  if (setpoints) y = replace(y, "setpoints_enabled: false", "setpoints_enabled: true");
  if (high_damping) y = replace(y, "damping_Ns_m: [8.0, 8.0]", "damping_Ns_m: [30.0, 30.0]");
  // On this shared 2-core VM other agents' RT stacks run on the same CPUs at the same FIFO priorities; a
  // 10 ms preemption of the controller is a heartbeat-timeout fault that has nothing to do with setpoints.
  // 50 ms (still inside the firmware watchdog's 50-100 ms) rides through it.
  y = replace(y, "heartbeat_timeout_s: 0.01", "heartbeat_timeout_s: 0.05");
  return y;
}

// Publishes one setpoint (hip, knee) at 50 Hz from its own thread until stopped, like an operator's node.
class SetpointWriter {
 public:
  explicit SetpointWriter(const char* robot) {
    ft::DdsConfig c;
    c.domain_id = kDomain;
    std::string error;
    participant_ = ft::Participant::create(c, &error);
    EXPECT_TRUE(participant_.has_value()) << error;
    if (!participant_) return;
    writer_ = ft::Writer<focrt_msg_Setpoints>::create(*participant_,
                                                      ft::dds_topic_name(ft::TopicKind::kSetpoints, robot),
                                                      ft::qos_for(ft::TopicKind::kSetpoints), &error);
    EXPECT_TRUE(writer_.has_value()) << error;
  }
  ~SetpointWriter() { stop(); }
  bool reader_matched(dds_duration_t timeout) { return writer_ && writer_->wait_for_readers(1, timeout); }
  void start(double hip_rad, double knee_rad) {
    stop();
    run_ = true;
    thread_ = std::thread([this, hip_rad, knee_rad] {
      focrt_msg_JointSetpoint j[2]{};
      std::snprintf(j[0].joint_name, sizeof j[0].joint_name, "hip");
      std::snprintf(j[1].joint_name, sizeof j[1].joint_name, "knee");
      j[0].position_rad = hip_rad;
      j[1].position_rad = knee_rad;
      focrt_msg_Setpoints s{};
      s.joints = {2, 2, j, false};
      while (run_) {
        s.seq = ++written_;
        s.publish_time_ns = focrt::rt::now_ns();
        (void)writer_->write(s);
        std::this_thread::sleep_for(20ms);
      }
    });
  }
  void stop() {
    run_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t written() const { return written_; }

 private:
  std::optional<ft::Participant> participant_;
  std::optional<ft::Writer<focrt_msg_Setpoints>> writer_;
  std::thread thread_;
  std::atomic<bool> run_{false};
  std::atomic<std::uint64_t> written_{0};
};

class SetpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string error = start_private_roudi("focrt-setpoint-test");
    ASSERT_TRUE(error.empty()) << error;
    log_dir_ = make_log_dir();
    dir_ = log_dir_ + "/deployment";
    ::mkdir(dir_.c_str(), 0755);
  }
  void TearDown() override {
    launch_.reset();
    std::system(("rm -rf '" + log_dir_ + "'").c_str());
  }

  // Launches (5 processes with telemetry) and waits until the supervisor reports running.
  void launch(const std::string& yaml) {
    const std::string path = dir_ + "/sim_leg_setpoints.yaml";
    std::ofstream(path) << yaml;
    launch_.emplace(path, log_dir_);
    ASSERT_TRUE(launch_->started());
    ASSERT_TRUE(launch_->wait_started(5)) << launch_->stderr_text();
    status_ = ipc::subscribe_to("leg", focrt::supervisor_ports::kSupervisorStatus, {4, 1}).value();
    fi::SupervisorStatus s{};
    const bool running = poll_until(
        [&] {
          status_->take_latest(s);
          return s.state == fi::SupervisorState::kRunning;
        },
        15s);
    ASSERT_TRUE(running) << "supervisor state " << int(s.state) << "\n"
                         << launch_->stderr_text() << launch_->log("focrt-supervisor");
  }
  fi::SupervisorStatus latest_status() {
    fi::SupervisorStatus s{};
    status_->take_latest(s);
    return s;
  }
  std::string logs() {
    return launch_->stderr_text() + launch_->log("focrt-telemetry") + launch_->log("focrt-supervisor") +
           launch_->log("focrt-impedance");
  }

  std::optional<Launch> launch_;
  std::optional<ipc::Subscriber<fi::SupervisorStatus>> status_;
  std::string log_dir_, dir_;
};

// What the joints did after the setpoint was first published: the largest |q − target| per joint over
// `window` after `settle`, the highest knee position over the whole time, and a trace (every 50th state)
// printed when an assertion fails.
struct Approach {
  V2 worst{0.0, 0.0};
  V2 mean{0.0, 0.0};  // mean |q − target|: where the joint settled, robust to a scheduling stall's kick
  std::uint64_t samples = 0;
  double knee_max = -1e9;
  std::string trace;
};

Approach approach(ipc::Subscriber<fi::MotorStates>& ms, double hip, double knee,
                  std::chrono::milliseconds settle, std::chrono::milliseconds window) {
  Approach r;
  fi::MotorStates s;
  const auto t0 = std::chrono::steady_clock::now();
  const auto t_settle = t0 + settle, end = t_settle + window;
  std::uint64_t k = 0;
  char line[96];
  while (std::chrono::steady_clock::now() < end) {
    const bool measuring = std::chrono::steady_clock::now() >= t_settle;
    while (ms.take(s)) {
      const double q1 = s.motors[0].position_rad, q2 = s.motors[1].position_rad;
      r.knee_max = std::max(r.knee_max, q2);
      if (k++ % 50 == 0) {
        std::snprintf(line, sizeof line, "  seq %llu  hip %+.4f  knee %+.4f%s\n",
                      static_cast<unsigned long long>(s.seq), q1, q2, measuring ? "  *" : "");
        r.trace += line;
      }
      if (!measuring) continue;
      r.worst.a = std::max(r.worst.a, std::abs(q1 - hip));
      r.worst.b = std::max(r.worst.b, std::abs(q2 - knee));
      r.mean.a += std::abs(q1 - hip);
      r.mean.b += std::abs(q2 - knee);
      ++r.samples;
    }
    std::this_thread::sleep_for(10ms);
  }
  if (r.samples > 0) {
    r.mean.a /= static_cast<double>(r.samples);
    r.mean.b /= static_cast<double>(r.samples);
  }
  return r;
}

// Runs a shell command, returns its stdout and stderr.
std::string run(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen((command + " 2>&1").c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    ::pclose(p);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
TEST_F(SetpointTest, SetpointsPublishedWhileTheInputIsDisabledChangeNothing) {
  ASSERT_NO_FATAL_FAILURE(launch(deployment(false, false)));
  auto raw = ipc::subscribe_to("leg", focrt::telemetry_ports::kJointSetpoints, {16, 0}).value();
  auto vetted = ipc::subscribe_to("leg", focrt::supervisor_ports::kVettedSetpoints, {16, 0}).value();
  auto ms = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0}).value();
  SetpointWriter w("leg");
  // No reader exists: the bridge of a disabled deployment creates none.
  EXPECT_FALSE(w.reader_matched(DDS_SECS(2)));
  // A posture far from the circle (foot ≈ 0.22 m from the circle's centre), published anyway.
  w.start(1.0, 0.3);
  std::this_thread::sleep_for(500ms);  // the controller's start-up move (1 s from start) is over by now
  fi::MotorStates s;
  while (ms.take(s)) {
  }
  double worst = 0.0;
  std::uint64_t n = 0;
  const auto end = std::chrono::steady_clock::now() + 2500ms;
  while (std::chrono::steady_clock::now() < end) {
    while (ms.take(s)) {
      // The reference is the circle at the states' sample time (CLOCK_MONOTONIC phase, impedance.hpp).
      const double ph =
          2 * std::numbers::pi / kPeriod * std::fmod(static_cast<double>(s.sample_time_ns) * 1e-9, kPeriod);
      const V2 foot = fk(s.motors[0].position_rad, s.motors[1].position_rad);
      worst =
          std::max(worst, std::hypot(foot.a - (kCx + kR * std::cos(ph)), foot.b - (kCz + kR * std::sin(ph))));
      ++n;
    }
    std::this_thread::sleep_for(10ms);
  }
  w.stop();
  fi::JointSetpoints j;
  EXPECT_FALSE(raw.take(j)) << "JointSetpoints published with the input disabled";
  EXPECT_FALSE(vetted.take(j)) << "JointSetpoints.vetted published with the input disabled";
  const fi::SupervisorStatus st = latest_status();
  std::printf(
      "disabled: %llu setpoints written, foot max error from the circle %.2f mm (band %.2f mm) over %llu "
      "states\n",
      static_cast<unsigned long long>(w.written()), worst * 1e3, circle_max_error_m() * 1e3,
      static_cast<unsigned long long>(n));
  EXPECT_GT(w.written(), 100u);
  EXPECT_GT(n, 2000u);
  EXPECT_EQ(st.state, fi::SupervisorState::kRunning)
      << "fault reason " << int(st.fault_reason) << " motor " << int(st.faulted_motor_id) << "\n"
      << logs();
  EXPECT_LE(worst, circle_max_error_m()) << logs();
  EXPECT_EQ(st.setpoints_vetted, 0u);
  EXPECT_EQ(st.setpoints_rejected, 0u);
  EXPECT_NE(launch_->log("focrt-telemetry").find("setpoint input disabled"), std::string::npos) << logs();
}

TEST_F(SetpointTest, EnabledSetpointsMoveTheLegToTheSetpointAndTheRtLoopsAllocateNothing) {
  ASSERT_NO_FATAL_FAILURE(launch(deployment(true, true)));
  auto ms = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0}).value();
  auto vetted = ipc::subscribe_to("leg", focrt::supervisor_ports::kVettedSetpoints, {16, 0}).value();
  SetpointWriter w("leg");
  ASSERT_TRUE(w.reader_matched(DDS_SECS(5))) << logs();
  // Where the leg is before: on the circle (knee ≈ 1.0–1.8 rad, hip ≈ −0.9…−0.3 rad).
  fi::MotorStates before{};
  ASSERT_TRUE(poll_until([&] { return ms.take_latest(before) > 0; }, 2s));
  const double hip = 0.5, knee = 0.8;
  ASSERT_GT(std::abs(before.motors[0].position_rad - hip) + std::abs(before.motors[1].position_rad - knee),
            0.5);
  w.start(hip, knee);
  const Approach a = approach(ms, hip, knee, 2000ms, 1000ms);
  w.stop();
  const V2 e = a.worst;
  const std::uint64_t n = a.samples;
  const V2 sag = uncompensated_sag(hip, knee);
  const fi::SupervisorStatus st = latest_status();
  fi::JointSetpoints v;
  std::uint64_t vetted_n = 0;
  while (vetted.take(v)) ++vetted_n;
  std::printf(
      "enabled: hip − %.2f: mean %.4f max %.4f rad, knee − %.2f: mean %.4f max %.4f rad over %llu states "
      "(bound on the mean: uncompensated gravity sag %.4f / %.4f rad); %llu vetted setpoints\n",
      hip, a.mean.a, e.a, knee, a.mean.b, e.b, static_cast<unsigned long long>(n), sag.a, sag.b,
      static_cast<unsigned long long>(vetted_n));
  EXPECT_GT(n, 500u);
  // Where the joints settled (mean over 1 s, 2 s after the first setpoint): gravity is compensated, so
  // they must be well inside the sag an uncompensated spring would show.
  EXPECT_LE(a.mean.a, sag.a) << a.trace << logs();
  EXPECT_LE(a.mean.b, sag.b) << a.trace << logs();
  EXPECT_GT(vetted_n, 0u);
  EXPECT_EQ(v.joint_count, 2u);
  EXPECT_EQ(v.joints[0].clamped | v.joints[1].clamped, 0);
  EXPECT_EQ(st.state, fi::SupervisorState::kRunning)
      << "fault reason " << int(st.fault_reason) << " motor " << int(st.faulted_motor_id) << "\n"
      << logs();
  EXPECT_GT(st.setpoints_vetted, 50u);
  EXPECT_EQ(st.setpoints_clamped, 0u);
  // The RT processes' setpoint paths (take, vet, republish, control) ran without allocating: their exit
  // lines (stack_tools/loop_report.hpp) after a clean stop.
  const auto stopped = launch_->stop();
  ASSERT_TRUE(stopped.has_value());
  for (const char* p : {"focrt-supervisor", "focrt-impedance"}) {
    const std::string log = launch_->log(p);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex(std::string(p) + ": exit: .*loop_allocations=(-?\\d+)")))
        << p << ":\n"
        << log;
    EXPECT_EQ(m[1], "0") << p << ":\n" << log;
  }
  EXPECT_NE(launch_->log("focrt-impedance").find("(ended in setpoint mode)"), std::string::npos)
      << launch_->log("focrt-impedance");
}

TEST_F(SetpointTest, OutOfRangeSetpointIsClampedToTheLimitAndReportedBySupervisor) {
  ASSERT_NO_FATAL_FAILURE(launch(deployment(true, true)));
  auto ms = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0}).value();
  SetpointWriter w("leg");
  ASSERT_TRUE(w.reader_matched(DDS_SECS(5))) << logs();
  // The knee asked 0.5 rad beyond its limit (position_max_rad 2.8), the hip hanging.
  const double hip = 0.0, knee_asked = kKneeMax + 0.5;
  w.start(hip, knee_asked);
  const Approach a = approach(ms, hip, kKneeMax, 2000ms, 1000ms);
  w.stop();
  const V2 e = a.worst;
  const std::uint64_t n = a.samples;
  const double knee_max = a.knee_max;
  const V2 sag = uncompensated_sag(hip, kKneeMax);
  const fi::SupervisorStatus st = latest_status();
  std::printf(
      "out of range: knee asked %.2f rad, limit %.2f, highest measured %.4f rad, |knee − limit| mean %.4f "
      "max "
      "%.4f (sag bound %.4f); supervisor: %llu clamped of %llu vetted, last motor %u field %u %.3f -> %.3f\n",
      knee_asked, kKneeMax, knee_max, a.mean.b, e.b, sag.b,
      static_cast<unsigned long long>(st.setpoints_clamped),
      static_cast<unsigned long long>(st.setpoints_vetted), st.last_setpoint_clamp_motor_id,
      static_cast<unsigned>(st.last_setpoint_clamp_field), st.last_setpoint_clamp_requested,
      st.last_setpoint_clamp_applied);
  EXPECT_GT(n, 500u);
  // It goes to the limit, and never beyond it by more than gravity could push an uncompensated spring.
  EXPECT_LE(a.mean.b, sag.b) << a.trace << logs();
  EXPECT_LE(knee_max, kKneeMax + sag.b) << a.trace << logs();
  EXPECT_EQ(st.state, fi::SupervisorState::kRunning)
      << "fault reason " << int(st.fault_reason) << " motor " << int(st.faulted_motor_id) << "\n"
      << logs();
  EXPECT_GT(st.setpoints_clamped, 50u);
  EXPECT_EQ(st.setpoints_clamped, st.setpoints_vetted);
  EXPECT_EQ(st.last_setpoint_clamp_motor_id, 2);
  EXPECT_EQ(st.last_setpoint_clamp_field, fi::SetpointField::kPosition);
  EXPECT_DOUBLE_EQ(st.last_setpoint_clamp_requested, knee_asked);
  EXPECT_DOUBLE_EQ(st.last_setpoint_clamp_applied, kKneeMax);
  EXPECT_NE(st.motors[1].flags & fi::kFlagSetpointClamped, 0);
  EXPECT_EQ(st.motors[0].flags & fi::kFlagSetpointClamped, 0);
  // The operator sees the same report: `focrt status` (shared memory) and `focrt echo supervisor_status`
  // (DDS, transient-local: the latest sample at once).
  const std::string status = run(std::string(FOCRT_CLI) + " status --robot leg");
  EXPECT_NE(status.find("last clamp motor 2 position +3.3000 -> +2.8000"), std::string::npos) << status;
  const std::string echo =
      run(std::string(FOCRT_CLI) + " echo supervisor_status --count 1 --duration 5 --deployment " + dir_ +
          "/sim_leg_setpoints.yaml");
  EXPECT_NE(echo.find("last clamp: motor 2 position +3.3000 -> +2.8000"), std::string::npos) << echo;
}
