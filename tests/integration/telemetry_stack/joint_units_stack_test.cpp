// Joint units are converted once, by focrt-can-transport, and every consumer shows the mechanical joint.
// One `focrt launch --demo` of config/sim_leg.yaml with the knee reversed and geared (direction −1, gear
// ratio 6: the firmware measures 6 rotor turns, the other way, per knee turn) is watched by every consumer
// at once, and each is compared with the simulator's truth (the SimTruth observer ring: the leg
// integrator's own joint angles and speeds, which do not depend on any focrt conversion):
//   - rt/joint_states, read by this process's DDS reader: position, velocity and effort;
//   - `focrt echo joint_states`: the same three, per printed sample;
//   - `focrt record` and the file read back: the MS lines' position, velocity and torque;
//   - `focrt status`: the knee's line, against the truth over the command's lifetime;
//   - the launcher's live status line (`knee=...`), against the truth when it was printed;
//   - the demo's tracking verdict: "tracked", and its RMS matching the foot error of the truth itself.
// The expected effort is the torque the knee's actuator must give for the motion the truth shows, computed
// here from the leg's physics (two_link_leg.hpp's published equations, independent of libs/robot): the
// inverse dynamics of the two point-mass links plus the rotor's own reflected inertia and friction (the
// firmware reports Kt·i_q at the rotor, part of which turns the rotor itself). Physics gives the signs and
// ratios: joint angle = direction · rotor angle / gear, joint torque = direction · gear · rotor torque, so
// a conversion applied twice or not at all is off by a factor 6 (or 36) and in sign.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/sim/sim_truth.hpp"
#include "focrt/telemetry/convert.hpp"
#include "focrt/telemetry/endpoint.hpp"
#include "focrt/telemetry/participant.hpp"
#include "focrt/telemetry/qos.hpp"
#include "focrt/telemetry/topics.hpp"
#include "focrt/test/stack_fixture.hpp"
#include "motor_sim_ports.hpp"
#include "supervisor_ports.hpp"

namespace fi = focrt::interfaces;
namespace ft = focrt::telemetry;
using namespace std::chrono_literals;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kDomain = 63;  // not the shipped 0, nor another telemetry test's domain
constexpr double kDemoS = 8.0;
// The knee as this test deploys it.
constexpr int kKneeDirection = -1;
constexpr double kKneeGear = 6.0;
// The leg of sim_leg.yaml (simulation.leg) and its motors' class (sim_preset x4114_class).
constexpr double kL1 = 0.12, kL2 = 0.12, kM1 = 0.3, kM2 = 0.2, kG = 9.81, kJointDamping = 0.01;

using focrt::rt::now_ns;

// sim_leg.yaml as shipped, except the knee (direction −1, gear 6, and its velocity limit 8 rad/s, which
// the transport's int16 velocity register still reads at 6:1: 30 rad/s would be 28.6 rev/s at the rotor,
// beyond its 8.19 rev/s, and the transport refuses that), this test's DDS domain, the Cyclone file
// by absolute path, and the supervisor's heartbeat timeout widened to 50 ms as the other whole-stack
// telemetry tests do (a shared 2-core VM stalls the controller for more than 10 ms now and then; a fault
// would end the run, and a fault is still a failure here).
std::string deployment_for_test(std::string yaml) {
  const auto knee = yaml.find("joint: knee");
  if (knee == std::string::npos) return "";
  std::string tail = yaml.substr(knee);
  tail = stack_test::replace(tail, "direction: 1\n    gear_ratio: 1.0", "direction: -1\n    gear_ratio: 6.0");
  tail = stack_test::replace(tail, "velocity_limit_rad_s: 30.0", "velocity_limit_rad_s: 8.0");
  yaml = yaml.substr(0, knee) + tail;
  yaml = stack_test::replace(yaml, "domain_id: 0", "domain_id: " + std::to_string(kDomain));
  yaml = stack_test::replace(yaml, "cyclonedds_config: config/cyclonedds.xml",
                             "cyclonedds_config: " FOCRT_CONFIG_DIR "/cyclonedds.xml");
  yaml = stack_test::replace(yaml, "heartbeat_timeout_s: 0.01", "heartbeat_timeout_s: 0.05");
  return yaml;
}

// ---- the truth and the physics
struct TruthPoint {
  std::int64_t t_ns = 0;    // SimTruth.publish_time_ns (CLOCK_MONOTONIC)
  std::int64_t sim_ns = 0;  // SimTruth.sim_time_ns (simulated time: even when the simulator catches up)
  double q[2] = {}, qd[2] = {}, qdd[2] = {};
  double foot_x = 0.0, foot_z = 0.0;
};

// Joint torques the actuators give for the motion (q, q̇, q̈): the leg's inverse dynamics plus the rotors'
// reflected inertia n²·J_r, viscous friction n²·b_r and Coulomb friction |n|·τc, with n = direction · gear
// (the rotor turns n times per joint turn). Index 0 hip (direction 1, gear 1), 1 knee.
std::array<double, 2> actuator_torque(const TruthPoint& p) {
  const auto motor = focrt::motor::x4114_class<double>();
  const double n[2] = {1.0, kKneeDirection * kKneeGear};
  const double c2 = std::cos(p.q[1]), s2 = std::sin(p.q[1]);
  const double m11 = kM1 * kL1 * kL1 + kM2 * (kL1 * kL1 + kL2 * kL2 + 2 * kL1 * kL2 * c2);
  const double m12 = kM2 * (kL2 * kL2 + kL1 * kL2 * c2), m22 = kM2 * kL2 * kL2;
  const double h = kM2 * kL1 * kL2 * s2;
  const double cor[2] = {-h * (2 * p.qd[0] * p.qd[1] + p.qd[1] * p.qd[1]), h * p.qd[0] * p.qd[0]};
  const double g12 = kM2 * kG * kL2 * std::sin(p.q[0] + p.q[1]);
  const double grav[2] = {(kM1 + kM2) * kG * kL1 * std::sin(p.q[0]) + g12, g12};
  const double mq[2] = {m11 * p.qdd[0] + m12 * p.qdd[1], m12 * p.qdd[0] + m22 * p.qdd[1]};
  std::array<double, 2> tau{};
  for (int j = 0; j < 2; ++j) {
    const double n2 = n[j] * n[j];
    tau[static_cast<std::size_t>(j)] =
        mq[j] + cor[j] + grav[j] + kJointDamping * p.qd[j] + n2 * motor.inertia_kgm2 * p.qdd[j] +
        n2 * motor.viscous_Nms_rad * p.qd[j] + std::abs(n[j]) * motor.coulomb_Nm * std::tanh(p.qd[j] / 0.01);
  }
  return tau;
}

class Truth {
 public:
  void add(const focrt::sim::SimTruth& t) {
    TruthPoint p;
    p.t_ns = t.publish_time_ns;
    p.sim_ns = t.sim_time_ns;
    for (std::uint32_t i = 0; i < t.motor_count && i < fi::kMaxMotors; ++i) {
      const int j = t.joints[i].id == 1 ? 0 : t.joints[i].id == 2 ? 1 : -1;
      if (j < 0) continue;
      p.q[j] = t.joints[i].position_rad;
      p.qd[j] = t.joints[i].velocity_rad_s;
    }
    p.foot_x = t.foot_x_m;
    p.foot_z = t.foot_z_m;
    pts_.push_back(p);
  }
  // Joint accelerations by central differences of the truth's speeds over ±5 ms of simulated time (the
  // publish times bunch up when the simulator catches up after a stall of this shared VM).
  void finish() {
    for (std::size_t k = 0; k < pts_.size(); ++k) {
      const std::size_t a = k >= 5 ? k - 5 : 0, b = std::min(k + 5, pts_.size() - 1);
      const double dt = static_cast<double>(pts_[b].sim_ns - pts_[a].sim_ns) * 1e-9;
      for (int j = 0; j < 2; ++j) pts_[k].qdd[j] = dt > 0 ? (pts_[b].qd[j] - pts_[a].qd[j]) / dt : 0.0;
    }
  }
  // The truth nearest to t (CLOCK_MONOTONIC), if one lies within 1.5 ms.
  std::optional<TruthPoint> at(std::int64_t t) const {
    auto it = std::lower_bound(pts_.begin(), pts_.end(), t,
                               [](const TruthPoint& p, std::int64_t v) { return p.t_ns < v; });
    std::optional<TruthPoint> best;
    for (auto c : {it, it == pts_.begin() ? it : it - 1}) {
      if (c == pts_.end()) continue;
      if (std::llabs(c->t_ns - t) <= 1'500'000 &&
          (!best || std::llabs(c->t_ns - t) < std::llabs(best->t_ns - t)))
        best = *c;
    }
    return best;
  }
  // Range of a knee value over [t0, t1].
  template <class F>
  std::pair<double, double> range(std::int64_t t0, std::int64_t t1, F&& value) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : pts_) {
      if (p.t_ns < t0 || p.t_ns > t1) continue;
      lo = std::min(lo, value(p));
      hi = std::max(hi, value(p));
    }
    return {lo, hi};
  }
  const std::vector<TruthPoint>& points() const { return pts_; }

 private:
  std::vector<TruthPoint> pts_;
};

// One measurement of the knee and hip from some consumer, at a CLOCK_MONOTONIC sample time.
struct Measured {
  std::int64_t t_ns = 0;
  double pos[2] = {}, vel[2] = {}, eff[2] = {};
};

struct Comparison {
  std::size_t n = 0;
  double pos_max_err[2] = {}, vel_slope[2] = {}, eff_slope[2] = {}, eff_rms_err[2] = {}, vel_rms_err[2] = {};
  double pos_rms_err[2] = {};
  std::size_t pos_outliers[2] = {};                   // samples more than kPositionOutlierRad from the truth
  double vel_slope_se[2] = {}, eff_slope_se[2] = {};  // standard errors of the slopes
};

constexpr double kPositionOutlierRad = 0.02;

// Compares measurements with the truth at their sample times. Slopes are least-squares gains through the
// origin (measured ≈ slope · expected): 1 for a right conversion, −1 for a lost sign, 1/6 or 6 (36) for a
// gear applied twice or missed.
Comparison compare(const std::vector<Measured>& ms, const Truth& truth) {
  Comparison c;
  double sv[2][2] = {}, se[2][2] = {}, ev[2] = {}, ee[2] = {}, ep[2] = {};
  for (const Measured& m : ms) {
    const auto t = truth.at(m.t_ns);
    if (!t) continue;
    const auto tau = actuator_torque(*t);
    ++c.n;
    for (int j = 0; j < 2; ++j) {
      const double pos_err = std::abs(m.pos[j] - t->q[j]);
      c.pos_max_err[j] = std::max(c.pos_max_err[j], pos_err);
      ep[j] += pos_err * pos_err;
      if (pos_err > kPositionOutlierRad) ++c.pos_outliers[j];
      sv[j][0] += m.vel[j] * t->qd[j];
      sv[j][1] += t->qd[j] * t->qd[j];
      se[j][0] += m.eff[j] * tau[static_cast<std::size_t>(j)];
      se[j][1] += tau[static_cast<std::size_t>(j)] * tau[static_cast<std::size_t>(j)];
      ev[j] += (m.vel[j] - t->qd[j]) * (m.vel[j] - t->qd[j]);
      ee[j] += (m.eff[j] - tau[static_cast<std::size_t>(j)]) * (m.eff[j] - tau[static_cast<std::size_t>(j)]);
    }
  }
  for (int j = 0; j < 2; ++j) {
    c.vel_slope[j] = sv[j][1] > 0 ? sv[j][0] / sv[j][1] : kNaN;
    c.eff_slope[j] = se[j][1] > 0 ? se[j][0] / se[j][1] : kNaN;
    c.vel_rms_err[j] = c.n ? std::sqrt(ev[j] / static_cast<double>(c.n)) : kNaN;
    c.pos_rms_err[j] = c.n ? std::sqrt(ep[j] / static_cast<double>(c.n)) : kNaN;
    c.eff_rms_err[j] = c.n ? std::sqrt(ee[j] / static_cast<double>(c.n)) : kNaN;
    // The slope's standard error: residual spread over the spread of the expected values.
    c.vel_slope_se[j] = sv[j][1] > 0 ? std::sqrt(ev[j] / static_cast<double>(c.n) / sv[j][1]) : kNaN;
    c.eff_slope_se[j] = se[j][1] > 0 ? std::sqrt(ee[j] / static_cast<double>(c.n) / se[j][1]) : kNaN;
  }
  return c;
}

// What a right conversion gives against the truth. Position: the encoder's resolution and up to 1.5 ms
// between the reply and the truth sample at <= 2 rad/s: within 0.02 rad, RMS <= 0.01 rad. A sample the
// loaded 2-core machine delayed (a reply held over from a late cycle) can be further off; at most 1 % of
// them (and one in a short window) may be, while a lost sign or a gear applied twice puts every sample of
// the moving knee 0.2 rad and more away. Velocity: the firmware's estimate
// (~0.1 rad/s of noise at the ungeared hip), RMS difference <= 0.15 rad/s. Effort: the current loop's
// ripple and the 10 ms difference quotient of q̈, RMS difference <= 0.04 N·m (the knee needs ~0.06-0.25
// N·m here, the hip ~0.1-0.35 N·m). Gains: 1 within 5 % plus three standard errors of the fit (a short
// window of a noisy estimate fits a less certain gain); a lost sign gives −1, a gear ratio applied twice
// or missed 1/6 or 6.
void expect_physical(const Comparison& c, const std::string& who, std::size_t min_samples) {
  SCOPED_TRACE(who);
  const char* names[] = {"hip", "knee"};
  std::printf("%-22s %4zu samples", who.c_str(), c.n);
  for (int j = 0; j < 2; ++j) {
    std::printf(
        " | %s pos err max %.4f rad (rms %.4f, %zu over %.2f), vel gain %.3f ± %.3f (rms err %.3f rad/s), "
        "effort gain %.3f ± %.3f (rms err %.4f Nm)",
        names[j], c.pos_max_err[j], c.pos_rms_err[j], c.pos_outliers[j], kPositionOutlierRad, c.vel_slope[j],
        c.vel_slope_se[j], c.vel_rms_err[j], c.eff_slope[j], c.eff_slope_se[j], c.eff_rms_err[j]);
  }
  std::printf("\n");
  ASSERT_GE(c.n, min_samples);
  for (int j = 0; j < 2; ++j) {
    SCOPED_TRACE(names[j]);
    EXPECT_LE(c.pos_rms_err[j], 0.01);
    EXPECT_LE(c.pos_outliers[j], std::max<std::size_t>(1, c.n / 100));
    EXPECT_LE(c.vel_rms_err[j], 0.15);
    EXPECT_NEAR(c.vel_slope[j], 1.0, 0.05 + 3.0 * c.vel_slope_se[j]);
    EXPECT_LE(c.eff_rms_err[j], 0.04);
    EXPECT_NEAR(c.eff_slope[j], 1.0, 0.05 + 3.0 * c.eff_slope_se[j]);
  }
}

// A CLI child (focrt status / echo / record) whose stdout and stderr go to a file.
class Cli {
 public:
  Cli(const std::string& name, std::vector<std::string> args, const std::string& dir) : name_(name) {
    out_ = dir + "/" + name + ".out";
    start_ns_ = now_ns();
    ok_ = group_.start(focrt::stack_tools::ChildSpec{name, FOCRT_CLI, std::move(args), out_, {}}).ok();
  }
  bool ok() const { return ok_; }
  // Reaps the child if it ended; true once it has (its exit status in status()).
  bool done() {
    if (end_ns_ != 0) return true;
    for (const auto& e : group_.reap()) {
      end_ns_ = now_ns();
      status_ = e.wait_status;
    }
    return end_ns_ != 0;
  }
  int status() const { return status_; }
  std::int64_t start_ns() const { return start_ns_; }
  std::int64_t end_ns() const { return end_ns_; }
  std::string output() const { return stack_test::read_file(out_); }

 private:
  std::string name_, out_;
  focrt::stack_tools::ProcessGroup group_;
  bool ok_ = false;
  std::int64_t start_ns_ = 0, end_ns_ = 0;
  int status_ = -1;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string f;
  std::istringstream in(s);
  while (std::getline(in, f, sep)) out.push_back(f);
  return out;
}

}  // namespace

TEST(JointUnitsStack, ReversedGearedKneeShowsTheMechanicalJointInEveryConsumer) {
  const std::string error = stack_test::start_private_roudi("focrt-joint-units");
  ASSERT_TRUE(error.empty()) << error;
  const std::string log_dir = stack_test::make_log_dir();
  stack_test::TempDeployment dep("sim_leg.yaml", deployment_for_test);
  ASSERT_NE(stack_test::read_file(dep.path).find("direction: -1\n    gear_ratio: 6.0"), std::string::npos);

  // The DDS reader of rt/joint_states, as a ROS 2 subscriber would use it (the topic table's QoS).
  ft::DdsConfig dds;
  dds.domain_id = kDomain;
  std::string dds_error;
  auto participant = ft::Participant::create(dds, &dds_error);
  ASSERT_TRUE(participant) << dds_error;
  auto js_reader = ft::Reader<sensor_msgs_msg_dds__JointState_>::create(
      *participant, ft::dds_topic_name(ft::TopicKind::kJointState, "leg"),
      ft::qos_for(ft::TopicKind::kJointState), &dds_error);
  ASSERT_TRUE(js_reader) << dds_error;
  const std::int64_t wall_minus_mono = ft::realtime_minus_monotonic_ns();

  auto truth_ring = focrt::ipc::observe("leg", focrt::motor_sim_ports::kSimTruth);
  auto status_ring = focrt::ipc::observe("leg", focrt::supervisor_ports::kSupervisorStatus, 1);
  Truth truth;
  std::vector<Measured> dds_samples;
  struct StatusLine {
    std::int64_t seen_ns;
    double knee;
  };
  std::vector<StatusLine> status_lines;
  std::size_t launch_out_read = 0;

  stack_test::Launch launch(dep.path, log_dir, {"--demo", "--duration", std::to_string(kDemoS)});
  ASSERT_TRUE(launch.started());
  std::int64_t running_ns = 0, last_running_ns = 0;
  std::optional<Cli> status_cli, echo_cli, record_cli;
  const std::string record_file = log_dir + "/run.csv";
  bool summary_printed = false;
  const std::regex knee_re("knee=([-+][0-9.]+)");
  const std::int64_t give_up = now_ns() + static_cast<std::int64_t>((kDemoS + 40.0) * 1e9);
  while (!summary_printed && now_ns() < give_up) {
    truth_ring.refresh();
    status_ring.refresh();
    focrt::sim::SimTruth t;
    while (truth_ring.take(t)) truth.add(t);
    fi::SupervisorStatus st;
    if (status_ring.take_latest(st) > 0 && st.state == fi::SupervisorState::kRunning) {
      if (running_ns == 0) running_ns = now_ns();
      last_running_ns = now_ns();
    }
    js_reader->take_each([&](const sensor_msgs_msg_dds__JointState_& s, const dds_sample_info_t&) {
      if (s.name._length != 2 || s.position._length != 2 || s.velocity._length != 2 || s.effort._length != 2)
        return;
      Measured m;
      m.t_ns = (static_cast<std::int64_t>(s.header.stamp.sec) * 1'000'000'000 + s.header.stamp.nanosec) -
               wall_minus_mono;
      for (int j = 0; j < 2; ++j) {
        m.pos[j] = s.position._buffer[j];
        m.vel[j] = s.velocity._buffer[j];
        m.eff[j] = s.effort._buffer[j];
      }
      dds_samples.push_back(m);
    });
    // The launcher's live status lines (non-tty: one a second), stamped when they appear.
    const std::string out = launch.stderr_text();
    for (std::size_t nl; (nl = out.find('\n', launch_out_read)) != std::string::npos;
         launch_out_read = nl + 1) {
      const std::string line = out.substr(launch_out_read, nl - launch_out_read);
      std::smatch m;
      if (line.find(" Hz  e2e") != std::string::npos && std::regex_search(line, m, knee_re))
        status_lines.push_back({now_ns(), std::stod(m[1])});
    }
    // After the start-up move (1 s) and a little settling, the CLI consumers run while the leg circles.
    if (running_ns != 0 && !status_cli && now_ns() - running_ns > 2'000'000'000) {
      status_cli.emplace("status", std::vector<std::string>{"status", "--deployment", dep.path}, log_dir);
      echo_cli.emplace(
          "echo", std::vector<std::string>{"echo", "joint_states", "--deployment", dep.path, "--count", "40"},
          log_dir);
      record_cli.emplace(
          "record",
          std::vector<std::string>{"record", record_file, "--deployment", dep.path, "--duration", "2"},
          log_dir);
      ASSERT_TRUE(status_cli->ok() && echo_cli->ok() && record_cli->ok());
    }
    for (auto* c : {&status_cli, &echo_cli, &record_cli}) {
      if (*c) (*c)->done();
    }
    // The launcher prints its summary after it has stopped the stack, its verdict last but the exit lines.
    summary_printed = out.find("  foot tracking ") != std::string::npos;
    std::this_thread::sleep_for(10ms);
  }
  const std::optional<int> launch_exit = launch.wait(30s);
  ASSERT_TRUE(launch_exit) << "the launcher did not end after --duration\n" << launch.stderr_text();
  ASSERT_NE(running_ns, 0) << launch.stderr_text() << launch.log("focrt-supervisor");
  ASSERT_TRUE(status_cli && echo_cli && record_cli) << launch.stderr_text();
  for (auto* c : {&status_cli, &echo_cli, &record_cli}) {
    ASSERT_TRUE(stack_test::poll_until([&] { return (*c)->done(); }, 10s));
    EXPECT_TRUE(WIFEXITED((*c)->status()) && WEXITSTATUS((*c)->status()) == 0) << (*c)->output();
  }
  truth.finish();
  ASSERT_GT(truth.points().size(), 4000u);                     // 1 kHz truth over most of the run
  const std::int64_t check_from = running_ns + 1'500'000'000;  // the knee is bent well away from 0 by then
  auto after_start = [&](std::vector<Measured> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [&](const Measured& m) { return m.t_ns < check_from; }),
            v.end());
    return v;
  };

  // 1. rt/joint_states.
  expect_physical(compare(after_start(dds_samples), truth), "rt/joint_states (DDS)", 300);

  // 2. focrt echo joint_states.
  {
    const std::string out = echo_cli->output();
    std::vector<Measured> echoed;
    std::istringstream in(out);
    std::string line;
    const std::regex head(R"(^--- joint_states stamp (\d+)\.(\d{9}) )");
    const std::regex joint(R"(^\s+(hip|knee)\s+pos\s+(\S+)\s+vel\s+(\S+)\s+effort\s+(\S+))");
    while (std::getline(in, line)) {
      std::smatch m;
      if (std::regex_search(line, m, head)) {
        echoed.push_back({});
        echoed.back().t_ns = std::stoll(m[1]) * 1'000'000'000 + std::stoll(m[2]) - wall_minus_mono;
      } else if (!echoed.empty() && std::regex_search(line, m, joint)) {
        const int j = m[1] == "hip" ? 0 : 1;
        echoed.back().pos[j] = std::stod(m[2]);
        echoed.back().vel[j] = std::stod(m[3]);
        echoed.back().eff[j] = std::stod(m[4]);
      }
    }
    EXPECT_GE(echoed.size(), 40u) << out;
    // The echo prints 4, 3 and 3 decimals: its own rounding is inside the tolerances.
    expect_physical(compare(echoed, truth), "focrt echo joint_states", 35);
  }

  // 3. focrt record, read back by its #columns header.
  {
    const std::string text = stack_test::read_file(record_file);
    std::istringstream in(text);
    std::string line;
    std::vector<std::string> cols;
    std::vector<Measured> recorded;
    while (std::getline(in, line)) {
      if (line.rfind("#columns MS ", 0) == 0) cols = split(line.substr(9), ' ');
      if (line.rfind("MS,", 0) != 0 || cols.empty()) continue;
      const auto f = split(line, ',');
      auto field = [&](const std::string& name) -> std::string {
        const auto it = std::find(cols.begin(), cols.end(), name);
        const auto k = static_cast<std::size_t>(it - cols.begin());  // cols[0] is the tag, like f[0]
        return it == cols.end() || k >= f.size() ? std::string() : f[k];
      };
      const std::string id = field("id");
      if (id != "1" && id != "2") continue;
      const int j = id == "1" ? 0 : 1;
      const std::int64_t t = std::stoll(field("sample_time_ns"));
      if (recorded.empty() || recorded.back().t_ns != t) recorded.push_back({t, {}, {}, {}});
      recorded.back().pos[j] = std::stod(field("position_rad"));
      recorded.back().vel[j] = std::stod(field("velocity_rad_s"));
      recorded.back().eff[j] = std::stod(field("torque_Nm"));
    }
    ASSERT_FALSE(cols.empty()) << "no #columns MS line in " << record_file;
    expect_physical(compare(recorded, truth), "focrt record (file)", 150);
  }

  // 4. focrt status: the knee's line against the truth over the command's lifetime.
  {
    const std::string out = status_cli->output();
    std::smatch m;
    const std::regex knee_line(
        R"(motor\s+2 knee\s+mode\s+\d+ fault\s+\d+ ok\s+pos\s+(\S+) rad vel\s+(\S+) rad/s torque\s+(\S+) Nm)");
    ASSERT_TRUE(std::regex_search(out, m, knee_line)) << out;
    const double pos = std::stod(m[1]), vel = std::stod(m[2]), torque = std::stod(m[3]);
    const auto t0 = status_cli->start_ns(), t1 = status_cli->end_ns();
    const auto q = truth.range(t0, t1, [](const TruthPoint& p) { return p.q[1]; });
    const auto qd = truth.range(t0, t1, [](const TruthPoint& p) { return p.qd[1]; });
    const auto tau = truth.range(t0, t1, [](const TruthPoint& p) { return actuator_torque(p)[1]; });
    std::printf(
        "focrt status knee: pos %+.4f (truth %+.4f..%+.4f) vel %+.3f (%+.3f..%+.3f) torque %+.3f "
        "(%+.3f..%+.3f)\n",
        pos, q.first, q.second, vel, qd.first, qd.second, torque, tau.first, tau.second);
    EXPECT_GE(pos, q.first - 0.02);
    EXPECT_LE(pos, q.second + 0.02);
    EXPECT_GE(vel, qd.first - 0.15);
    EXPECT_LE(vel, qd.second + 0.15);
    EXPECT_GE(torque, tau.first - 0.05);
    EXPECT_LE(torque, tau.second + 0.05);
  }

  // 5. The launcher's status line: its knee against the truth of the 200 ms before the line appeared (the
  //    launcher prints the newest states it polled at 20 Hz; this loop reads its output every 10 ms).
  {
    std::size_t checked = 0;
    for (const auto& s : status_lines) {
      if (s.seen_ns < check_from) continue;
      const auto q =
          truth.range(s.seen_ns - 200'000'000, s.seen_ns, [](const TruthPoint& p) { return p.q[1]; });
      std::printf("status line knee=%+.3f, truth %+.3f..%+.3f\n", s.knee, q.first, q.second);
      EXPECT_GE(s.knee, q.first - 0.02);
      EXPECT_LE(s.knee, q.second + 0.02);
      ++checked;
    }
    EXPECT_GE(checked, 3u) << launch.stderr_text();
  }

  // 6. The demo's verdict, and its figure against the truth's own foot error over the same span (the
  //    probe measures from kStartupMoveS + kTrackingSettleS after running: 2 s). The reference is the
  //    deployment's circle, a function of CLOCK_MONOTONIC time: centre (0, −0.18) m, radius 0.03 m, 2 s.
  {
    const std::string out = launch.stderr_text();
    std::smatch m;
    const std::regex verdict(
        R"(foot tracking\s+RMS ([0-9.]+) mm, max ([0-9.]+) mm over (\d+) samples \(tolerance RMS ([0-9.]+) mm, max ([0-9.]+) mm\) -> (tracked|NOT TRACKED))");
    ASSERT_TRUE(std::regex_search(out, m, verdict)) << out;
    const double demo_rms_mm = std::stod(m[1]), tol_rms_mm = std::stod(m[4]), tol_max_mm = std::stod(m[5]);
    EXPECT_EQ(m[6], "tracked") << out;
    double sq = 0.0, worst = 0.0;
    std::size_t n = 0;
    for (const auto& p : truth.points()) {
      // Until the launcher stops the stack: the leg falls once the controller is gone.
      if (p.t_ns < running_ns + 2'000'000'000 || p.t_ns > last_running_ns - 200'000'000) continue;
      const double ph = std::numbers::pi * std::fmod(static_cast<double>(p.t_ns) * 1e-9, 2.0);
      const double e = std::hypot(p.foot_x - 0.03 * std::cos(ph), p.foot_z - (-0.18 + 0.03 * std::sin(ph)));
      sq += e * e;
      worst = std::max(worst, e);
      ++n;
    }
    ASSERT_GT(n, 1000u);
    const double truth_rms_mm = std::sqrt(sq / static_cast<double>(n)) * 1e3;
    std::printf("demo foot tracking RMS %.2f mm; truth's foot RMS %.2f mm, max %.2f mm over %zu samples\n",
                demo_rms_mm, truth_rms_mm, worst * 1e3, n);
    EXPECT_LE(truth_rms_mm, tol_rms_mm);
    EXPECT_LE(worst * 1e3, tol_max_mm);
    // The demo sees the foot through the encoders and forward kinematics: the same foot within the
    // encoders' resolution and the few ms between a states sample and a truth sample (~0.1 m/s · 2 ms).
    EXPECT_NEAR(demo_rms_mm, truth_rms_mm, 0.3 + 0.2 * truth_rms_mm);
  }
  ASSERT_TRUE(WIFEXITED(*launch_exit));
  EXPECT_EQ(WEXITSTATUS(*launch_exit), 0) << launch.stderr_text();
  std::system(("rm -rf '" + log_dir + "'").c_str());
}
