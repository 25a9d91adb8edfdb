// Multi-process tests of the real binaries (focrt launch, focrt-motor-sim, focrt-can-transport,
// focrt-supervisor, focrt-impedance) on a private RouDi: the leg tracks its foot trajectory within a
// tolerance derived here from the stiffness and the load, the RT loops allocate nothing after activation,
// SIGTERM leaves nothing behind, and the fault reactions (controller, supervisor and transport
// killed, a motor fault, SIGKILL while publishing, RouDi missing, bad deployments).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>

#include "can_transport_ports.hpp"
#include "focrt/can/sim_bus.hpp"
#include "focrt/interfaces/diagnostic.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/client.hpp"
#include "focrt/sim/sim_truth.hpp"
#include "focrt/test/stack_fixture.hpp"
#include "motor_sim_ports.hpp"
#include "supervisor_ports.hpp"

namespace fi = focrt::interfaces;
namespace ipc = focrt::ipc;
using namespace stack_test;
using namespace std::chrono_literals;

namespace {

constexpr std::int64_t kPeriodNs = 1'000'000;  // every deployment here runs at 1 kHz

class StackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A process registers with iceoryx once: several tests in one run (or --gtest_repeat) share the RouDi
    // and the runtime of the first one.
    const std::string error = start_private_roudi("focrt-stack-test");
    ASSERT_TRUE(error.empty()) << error;
    log_dir_ = make_log_dir();
  }
  void TearDown() override {
    launch_.reset();
    focrt::ipc::remove_stale_observer_rings();  // rings of the processes a test SIGKILLed
    std::system(("rm -rf '" + log_dir_ + "'").c_str());
  }

  // Launches the deployment and waits until the supervisor reports `running`.
  void launch_and_wait_running(const std::string& path, std::size_t processes, const std::string& robot) {
    launch_.emplace(path, log_dir_);
    ASSERT_TRUE(launch_->started());
    ASSERT_TRUE(launch_->wait_started(processes)) << launch_->stderr_text();
    auto st = ipc::subscribe_to(robot, focrt::supervisor_ports::kSupervisorStatus, {4, 1});
    ASSERT_TRUE(st.ok());
    fi::SupervisorStatus s{};
    const bool running = poll_until(
        [&] {
          st->take_latest(s);
          return s.state == fi::SupervisorState::kRunning;
        },
        15s);
    ASSERT_TRUE(running) << "supervisor state " << int(s.state) << " reason " << int(s.fault_reason) << "\n"
                         << launch_->stderr_text() << launch_->log("focrt-supervisor");
  }

  std::optional<Launch> launch_;
  std::string log_dir_;
};

// ---------------------------------------------------------------------------------------------------------
// The tolerance, derived independently of libs/robot. The Cartesian spring K (300 N/m) deflects by the
// forces the impedance law does not supply itself:
//   - inertia: no acceleration feed-forward, so the spring must accelerate the leg along the circle:
//     F_dyn ≤ (m1 + m2)·r·ω² (the whole leg's mass at the foot bounds its effective mass there);
//   - friction: the simulated joints' viscous damping b·q̇, seen at the foot through J⁻ᵀ;
//   - gravity: compensated with the same model the simulator uses, so no static term (a mismatch would add
//     |J⁻ᵀ ΔG| / K);
//   - delay: the spring acts on states two cycles old at most (sample → command applied): v·2T.
// e = (F_dyn + F_fric)/K + v·2T, evaluated at the worst point of the circle. Bands: RMS ≤ 1.5·e + 0.5 mm,
// max ≤ 2.5·e + 1 mm (current-loop lag, Coriolis terms and sensor resolution are not in e).
struct Tolerance {
  double e_m, rms_m, max_m;
};

Tolerance derive_leg_tolerance() {
  const double l1 = 0.12, l2 = 0.12, m1 = 0.3, m2 = 0.2, b = 0.01, k = 300.0;
  const double cx = 0.0, cz = -0.18, r = 0.03, period = 2.0, T = 1e-3;
  const double w = 2 * std::numbers::pi / period;
  const double v = r * w, a = r * w * w;
  double worst = 0.0;
  for (int i = 0; i < 64; ++i) {
    const double ph = 2 * std::numbers::pi * i / 64;
    const double x = cx + r * std::cos(ph), z = cz + r * std::sin(ph);
    const double vx = -v * std::sin(ph), vz = v * std::cos(ph);
    // Inverse kinematics (knee forward), Jacobian, q̇ = J⁻¹ẋ, friction force F = J⁻ᵀ b q̇.
    const double c2 = (x * x + z * z - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    const double q2 = std::acos(c2);
    const double q1 = std::atan2(x, -z) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    const double j11 = l1 * std::cos(q1) + l2 * std::cos(q1 + q2), j12 = l2 * std::cos(q1 + q2);
    const double j21 = l1 * std::sin(q1) + l2 * std::sin(q1 + q2), j22 = l2 * std::sin(q1 + q2);
    const double det = j11 * j22 - j12 * j21;
    const double qd1 = (j22 * vx - j12 * vz) / det, qd2 = (-j21 * vx + j11 * vz) / det;
    // F = J⁻ᵀ τ: solve Jᵀ F = τ.
    const double t1 = b * qd1, t2 = b * qd2;
    const double fx = (j22 * t1 - j21 * t2) / det, fz = (-j12 * t1 + j11 * t2) / det;
    const double e = ((m1 + m2) * a + std::hypot(fx, fz)) / k + v * 2 * T;
    worst = std::max(worst, e);
  }
  return {worst, 1.5 * worst + 0.5e-3, 2.5 * worst + 1e-3};
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
TEST_F(StackTest, LegTracksItsFootTrajectoryWithinTheToleranceFromStiffnessAndLoad) {
  TempDeployment dep("sim_leg.yaml", test_tuning);
  auto truth = ipc::subscribe_to("leg", focrt::motor_sim_ports::kSimTruth, {256, 0});
  ASSERT_TRUE(truth.ok());
  launch_and_wait_running(dep.path, 4, "leg");
  // The start-up move (1 s) and one more second of settling, then 6 s = three revolutions.
  std::this_thread::sleep_for(2s);
  {
    focrt::sim::SimTruth old;
    truth->take_latest(old);
  }
  double sq = 0.0, worst = 0.0;
  std::uint64_t n = 0;
  const auto end = std::chrono::steady_clock::now() + 6s;
  focrt::sim::SimTruth t;
  while (std::chrono::steady_clock::now() < end) {
    while (truth->take(t)) {
      ASSERT_EQ(t.foot_valid, 1);
      // The reference is a function of CLOCK_MONOTONIC time (impedance.hpp): circle phase ω·t.
      const double ts = std::fmod(static_cast<double>(t.publish_time_ns) * 1e-9, 2.0);
      const double ph = std::numbers::pi * ts;
      const double e =
          std::hypot(t.foot_x_m - 0.03 * std::cos(ph), t.foot_z_m - (-0.18 + 0.03 * std::sin(ph)));
      sq += e * e;
      worst = std::max(worst, e);
      ++n;
    }
    std::this_thread::sleep_for(20ms);
  }
  const Tolerance tol = derive_leg_tolerance();
  const double rms = std::sqrt(sq / static_cast<double>(n));
  RecordProperty("tracking_rms_mm", std::to_string(rms * 1e3));
  RecordProperty("tracking_max_mm", std::to_string(worst * 1e3));
  std::printf(
      "foot tracking over %llu samples: RMS %.3f mm, max %.3f mm; derived e %.3f mm -> bands %.3f / %.3f "
      "mm\n",
      static_cast<unsigned long long>(n), rms * 1e3, worst * 1e3, tol.e_m * 1e3, tol.rms_m * 1e3,
      tol.max_m * 1e3);
  EXPECT_GT(n, 4000u);  // ~1 kHz truth for 6 s
  EXPECT_LE(rms, tol.rms_m);
  EXPECT_LE(worst, tol.max_m);
}

TEST_F(StackTest, ControllerKilledSupervisorCommandsTheSafeActionWithinTwentyCycles) {
  TempDeployment dep("sim_leg.yaml", test_tuning);  // safe_action: damp, damping_kd_scale 1
  auto cmds = ipc::subscribe_to("leg", focrt::supervisor_ports::kMotorCommands, {256, 0});
  ASSERT_TRUE(cmds.ok());
  launch_and_wait_running(dep.path, 4, "leg");
  std::this_thread::sleep_for(500ms);
  // Vetted torque commands carry kp_scale = kd_scale = 0; the damp action kp_scale 0, kd_scale 1, no torque.
  fi::MotorCommands c;
  std::uint64_t last_vetted = 0, first_safe = 0;
  auto classify = [&] {
    while (cmds->take(c)) {
      const auto& m = c.motors[0];
      const bool damp = m.mode == fi::MotorMode::kPosition && m.kp_scale == 0.0 && m.kd_scale == 1.0 &&
                        m.feedforward_torque_Nm == 0.0;
      if (!damp && m.mode == fi::MotorMode::kPosition) last_vetted = c.source_seq;
      if (damp && first_safe == 0) first_safe = c.source_seq;
    }
    return first_safe != 0;
  };
  classify();
  ASSERT_EQ(first_safe, 0u);
  ASSERT_EQ(::kill(launch_->pids().at("focrt-impedance"), SIGKILL), 0);
  poll_until(classify, 3s, 5ms);
  ASSERT_NE(first_safe, 0u) << launch_->log("focrt-supervisor");
  ASSERT_NE(last_vetted, 0u);
  const std::uint64_t cycles = first_safe - last_vetted;
  std::printf(
      "controller killed: last vetted command answered cycle %llu, damp from cycle %llu: %llu cycles\n",
      static_cast<unsigned long long>(last_vetted), static_cast<unsigned long long>(first_safe),
      static_cast<unsigned long long>(cycles));
  EXPECT_LE(cycles * kPeriodNs, 20'000'000);
  auto st = ipc::subscribe_to("leg", focrt::supervisor_ports::kSupervisorStatus, {4, 1});
  fi::SupervisorStatus s{};
  ASSERT_TRUE(poll_until([&] { return st->take_latest(s) > 0; }, 2s));
  EXPECT_EQ(s.fault_reason, fi::FaultReason::kHeartbeatTimeout);
  EXPECT_EQ(s.state, fi::SupervisorState::kSafe);
}

// Records MotorStates until every motor reports the firmware's watchdog mode (11, position timeout).
// Returns the sample time of the first such states, 0 if it never came.
std::int64_t wait_all_timed_out(ipc::Subscriber<fi::MotorStates>& states, std::chrono::milliseconds timeout) {
  fi::MotorStates s;
  std::int64_t at = 0;
  poll_until(
      [&] {
        while (states.take(s)) {
          bool all = s.motor_count > 0;
          for (std::size_t i = 0; i < s.motor_count; ++i) {
            all = all && s.motors[i].stale == 0 && s.motors[i].mode == fi::MotorMode::kPositionTimeout;
          }
          if (all && at == 0) at = s.sample_time_ns;
        }
        return at != 0;
      },
      timeout, 5ms);
  return at;
}

TEST_F(StackTest, SupervisorKilledEveryMotorStopsThroughTheFirmwareWatchdog) {
  TempDeployment dep("sim_leg.yaml", test_tuning);  // supervisor.command_timeout_s 0.05, sent per command
  auto cmds = ipc::subscribe_to("leg", focrt::supervisor_ports::kMotorCommands, {256, 0});
  auto states = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0});
  ASSERT_TRUE(cmds.ok() && states.ok());
  launch_and_wait_running(dep.path, 4, "leg");
  std::this_thread::sleep_for(500ms);
  fi::MotorCommands c;
  std::int64_t last_cmd_pub = 0;
  while (cmds->take(c)) last_cmd_pub = std::max(last_cmd_pub, c.publish_time_ns);
  ASSERT_EQ(::kill(launch_->pids().at("focrt-supervisor"), SIGKILL), 0);
  std::this_thread::sleep_for(30ms);
  while (cmds->take(c)) last_cmd_pub = std::max(last_cmd_pub, c.publish_time_ns);
  ASSERT_NE(last_cmd_pub, 0);
  // The last command reaches the bus at the first transport cycle after it was published.
  const std::int64_t stop_at = wait_all_timed_out(*states, 2000ms);
  ASSERT_NE(stop_at, 0) << "motors never reported the watchdog timeout";
  const double elapsed_ms = static_cast<double>(stop_at - last_cmd_pub) * 1e-6;
  std::printf("supervisor killed: motors in watchdog timeout %.2f ms after the last vetted command\n",
              elapsed_ms);
  // Timeout 50 ms + one cycle; + 1 cycle for the transport to send the last command; + 5 ms: the simulator
  // runs up to a few ms behind real time on this loaded VM (its LoopStats report it).
  EXPECT_LE(elapsed_ms, 50.0 + 2.0 + 5.0);
  EXPECT_GE(elapsed_ms, 50.0 - 1.0);  // not earlier than the watchdog allows: it really was the watchdog
}

TEST_F(StackTest, TransportKilledEveryMotorStopsThroughTheFirmwareWatchdog) {
  TempDeployment dep("sim_leg.yaml", test_tuning);
  auto cmds = ipc::subscribe_to("leg", focrt::supervisor_ports::kMotorCommands, {256, 0});
  auto states = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0});
  ASSERT_TRUE(cmds.ok() && states.ok());
  launch_and_wait_running(dep.path, 4, "leg");
  std::this_thread::sleep_for(500ms);
  fi::MotorStates s;
  std::int64_t last_sample = 0;
  while (states->take(s)) last_sample = std::max(last_sample, s.sample_time_ns);
  ASSERT_EQ(::kill(launch_->pids().at("focrt-can-transport"), SIGKILL), 0);
  const std::int64_t killed = focrt::rt::now_ns();
  std::this_thread::sleep_for(5ms);
  while (states->take(s)) last_sample = std::max(last_sample, s.sample_time_ns);
  // Nothing reaches the motors now. The test becomes a host on the simulated bus and only queries
  // (no command: a query never feeds the watchdog), every millisecond, until both report mode 11.
  auto bus = focrt::can::SimBus::open("leg-bus0");
  ASSERT_TRUE(bus.bus) << bus.error;
  std::array<std::int64_t, 2> timed_out_at{0, 0};
  const std::array<std::uint8_t, 2> ids{1, 2};
  const std::int64_t give_up = killed + 2'000'000'000;
  while (focrt::rt::now_ns() < give_up && (timed_out_at[0] == 0 || timed_out_at[1] == 0)) {
    for (std::size_t i = 0; i < 2; ++i) {
      focrt::protocol::FrameWriter w;
      focrt::protocol::QueryFormat q;
      ASSERT_TRUE(focrt::protocol::add_query(w, q));
      const auto payload = w.finish();
      focrt::can::Frame f;
      f.id = focrt::protocol::make_can_id({0, ids[i], true, 0});
      f.extended = f.id > focrt::protocol::kMaxStandardCanId;
      f.fd = true;
      f.brs = true;
      f.len = static_cast<std::uint8_t>(payload.size());
      std::copy(payload.begin(), payload.end(), f.data.begin());
      (void)bus.bus->send(f);
    }
    const std::int64_t until = focrt::rt::now_ns() + 1'000'000;
    focrt::can::Received r;
    while (focrt::rt::now_ns() < until) {
      if (bus.bus->receive(r, std::chrono::microseconds(200)) != focrt::can::Status::kOk || r.is_error)
        continue;
      const auto from = focrt::protocol::parse_can_id(r.frame.id).source;
      focrt::protocol::ServoState<double> st;
      (void)focrt::protocol::parse_servo_reply(r.frame.payload(), st);
      for (std::size_t i = 0; i < 2; ++i) {
        if (from == ids[i] && st.mode && *st.mode == 11 && timed_out_at[i] == 0)
          timed_out_at[i] = r.rx_time_ns;
      }
    }
  }
  ASSERT_NE(timed_out_at[0], 0);
  ASSERT_NE(timed_out_at[1], 0);
  ASSERT_NE(last_sample, 0);
  // The last command frames left with the last published cycle (sample time = its start).
  for (std::size_t i = 0; i < 2; ++i) {
    const double ms = static_cast<double>(timed_out_at[i] - last_sample) * 1e-6;
    std::printf("transport killed: motor %u in watchdog timeout %.2f ms after the last cycle's commands\n",
                ids[i], ms);
    EXPECT_LE(ms, 50.0 + 1.0 + 1.0 + 5.0);  // timeout + one cycle + the query period + simulator lag (above)
    EXPECT_GE(ms, 50.0 - 1.0);
  }
}

TEST_F(StackTest, MotorReportingAFaultPutsTheSupervisorInSafeNamingMotorAndCode) {
  TempDeployment dep("sim_leg.yaml", test_tuning);
  launch_and_wait_running(dep.path, 4, "leg");
  // Inject a real firmware fault through the transport's diagnostic proxy: a fault temperature below the
  // winding's present temperature makes motor 2's firmware latch over-temperature (moteus fault 38).
  auto req =
      ipc::create_publisher("leg", focrt::supervisor_ports::kDiagnosticRequest);  // as the supervisor does
  auto rep = ipc::subscribe_to("leg", focrt::can_transport_ports::kDiagnosticReply, {8, 0});
  ASSERT_TRUE(req.ok() && rep.ok());
  std::uint64_t seq = 1000;
  for (const char* line : {"conf set servo.derate_temperature 5", "conf set servo.fault_temperature 10"}) {
    ASSERT_TRUE(poll_until([&] { return req->has_subscribers(); }, 2s));
    fi::DiagnosticRequest r;
    r.motor_id = 2;
    r.seq = ++seq;
    r.publish_time_ns = focrt::rt::now_ns();
    ASSERT_TRUE(fi::set_request_text(r, line));
    ASSERT_TRUE(req->publish(r));
    fi::DiagnosticReply reply;
    bool got = false;
    ASSERT_TRUE(poll_until(
        [&] {
          while (rep->take(reply)) got = got || reply.seq == seq;
          return got;
        },
        2s));
    EXPECT_EQ(reply.ok, 1) << std::string(reply.text_view());
  }
  auto st = ipc::subscribe_to("leg", focrt::supervisor_ports::kSupervisorStatus, {4, 1});
  fi::SupervisorStatus s{};
  ASSERT_TRUE(poll_until(
      [&] {
        st->take_latest(s);
        return s.state == fi::SupervisorState::kSafe;
      },
      3s))
      << "state " << int(s.state);
  EXPECT_EQ(s.fault_reason, fi::FaultReason::kMotorFault);
  EXPECT_EQ(s.faulted_motor_id, 2);
  EXPECT_EQ(s.fault_code, 38);
}

// `focrt status` as a separate process (it reads the observer rings, no RouDi involved): its first lines.
std::string focrt_status(const std::string& deployment, const std::string& log) {
  focrt::stack_tools::ProcessGroup g;
  if (!g.start({"focrt", FOCRT_CLI, {"status", "--deployment", deployment}, log, {}}).ok()) return {};
  poll_until([&] { return !g.reap().empty(); }, 10s);
  return read_file(log);
}

// A new process that registers with RouDi and subscribes to MotorStates (focrt_ipc_peer receive): its exit
// status, 0 once 200 samples arrived; -1 if it did not end within 10 s (RouDi not serving).
int new_iceoryx_subscriber(const std::string& log) {
  focrt::stack_tools::ProcessGroup g;
  if (!g.start({"peer", FOCRT_IPC_PEER, {"receive", "leg", "200"}, log, {}}).ok()) return -2;
  std::vector<focrt::stack_tools::ProcessGroup::Exit> exits;
  poll_until([&] { return !(exits = g.reap()).empty(); }, 10s);
  if (exits.empty()) return -1;
  return WIFEXITED(exits[0].wait_status) ? WEXITSTATUS(exits[0].wait_status) : -3;
}

// SIGKILL of one stack process while it publishes at 1 kHz (github.com/eclipse-iceoryx/iceoryx/issues/2193,
// docs/host-stack.md "Process
// death"). A process killed inside a publish leaves its port's shared-memory mutex locked for ever; RouDi
// blocks on it for good when it removes the dead process (its monitoring, 1.5 s after the death) or when a
// subscriber of that port comes or goes, and from then on nothing can register or connect. What must hold:
// the survivors keep their loops and keep publishing (an observer subscribed before the kill keeps receiving
// the survivors' topics), `focrt status` before and well after those 1.5 s sees the stack, a process that
// registers anew and subscribes to the transport's MotorStates then receives them (when the transport is
// not the victim: a new subscriber of a dead publisher's topic is the wedge of docs/host-stack.md, which
// observers avoid by reading observer rings), and RouDi's service threads never stay blocked
// (ipc::RoudiWatchdog, sampled throughout).
struct AfterKill {
  std::string status_500ms, status_2500ms;          // `focrt status` output at those times after the kill
  int subscriber_500ms = 0, subscriber_2500ms = 0;  // new_iceoryx_subscriber() exit status then
  std::uint64_t observed_states = 0;  // MotorStates the pre-kill observer took in the last 500 ms
  std::string roudi_wedged;           // the watchdog's finding ("" = RouDi served throughout)
};

class StackSigkillTest : public StackTest {
 protected:
  AfterKill kill_while_publishing(const std::string& victim) {
    AfterKill r;
    TempDeployment dep("sim_leg.yaml", test_tuning);
    auto states = ipc::subscribe_to("leg", focrt::can_transport_ports::kMotorStates, {256, 0});
    EXPECT_TRUE(states.ok());
    launch_and_wait_running(dep.path, 4, "leg");
    if (HasFatalFailure()) return r;
    std::this_thread::sleep_for(300ms);  // in steady state: every loop publishing at 1 kHz
    focrt::ipc::RoudiWatchdog watchdog(private_roudi()->pid(), 1000ms);
    EXPECT_EQ(::kill(launch_->pids().at(victim), SIGKILL), 0);
    const auto killed = std::chrono::steady_clock::now();
    // Samples the watchdog while waiting until `at` after the kill.
    auto wait_until = [&](std::chrono::milliseconds at) {
      while (std::chrono::steady_clock::now() < killed + at) {
        if (r.roudi_wedged.empty()) r.roudi_wedged = watchdog.poll(focrt::rt::now_ns());
        std::this_thread::sleep_for(20ms);
      }
    };
    const bool states_alive = victim != "focrt-can-transport";
    wait_until(500ms);
    r.status_500ms = focrt_status(dep.path, log_dir_ + "/status1.log");
    if (states_alive) r.subscriber_500ms = new_iceoryx_subscriber(log_dir_ + "/peer1.log");
    wait_until(2500ms);  // past the 1.5 s after which a monitoring RouDi removes the dead process
    r.status_2500ms = focrt_status(dep.path, log_dir_ + "/status2.log");
    if (states_alive) r.subscriber_2500ms = new_iceoryx_subscriber(log_dir_ + "/peer2.log");
    fi::MotorStates m;
    while (states->take(m)) {
    }
    const auto window_end = std::chrono::steady_clock::now() + 500ms;
    while (std::chrono::steady_clock::now() < window_end) {
      while (states->take(m)) ++r.observed_states;
      if (r.roudi_wedged.empty()) r.roudi_wedged = watchdog.poll(focrt::rt::now_ns());
      std::this_thread::sleep_for(20ms);
    }
    for (const auto& [name, pid] : launch_->pids()) {
      if (name != victim) {
        EXPECT_FALSE(process_gone(pid)) << name << " died after " << victim << " was killed";
      }
    }
    return r;
  }

  static int status_rate_hz(const std::string& out) {
    static const std::regex rate("robot leg: (\\d+) Hz");
    std::smatch m;
    return std::regex_search(out, m, rate) ? std::stoi(m[1]) : 0;
  }
};

TEST_F(StackSigkillTest, ControllerKilledWhilePublishingLeavesTheStackServingObservers) {
  const AfterKill r = kill_while_publishing("focrt-impedance");
  EXPECT_EQ(r.roudi_wedged, "");
  for (const std::string& out : {r.status_500ms, r.status_2500ms}) {
    EXPECT_GT(status_rate_hz(out), 700)
        << out;  // 1 kHz, less what this loaded VM costs it  // the transport's loop, seen by a new process
    // Safe, for the controller's silence ("controller heartbeat timeout") — or for a stale motor when the
    // loaded VM's simulator fell behind before that; either way the supervisor's loop goes on and reports.
    EXPECT_NE(out.find("supervisor: safe"), std::string::npos) << out;
  }
  EXPECT_GT(r.observed_states, 400u);  // 1 kHz for 500 ms, to the observer subscribed before the kill
  EXPECT_EQ(r.subscriber_500ms, 0);    // a new process registers, subscribes and receives
  EXPECT_EQ(r.subscriber_2500ms, 0);
}

TEST_F(StackSigkillTest, SupervisorKilledWhilePublishingLeavesTheStackServingObservers) {
  const AfterKill r = kill_while_publishing("focrt-supervisor");
  EXPECT_EQ(r.roudi_wedged, "");
  // The transport keeps its loop; with no vetted command the motors' firmware watchdog has stopped them
  // (mode 11), which is what a new observer must see.
  for (const std::string& out : {r.status_500ms, r.status_2500ms}) {
    EXPECT_GT(status_rate_hz(out), 700) << out;  // 1 kHz, less what this loaded VM costs it
    EXPECT_NE(out.find("mode 11"), std::string::npos) << out;
  }
  EXPECT_GT(r.observed_states, 400u);
  EXPECT_EQ(r.subscriber_500ms, 0);
  EXPECT_EQ(r.subscriber_2500ms, 0);
}

TEST_F(StackSigkillTest, TransportKilledWhilePublishingLeavesTheStackServingObservers) {
  const AfterKill r = kill_while_publishing("focrt-can-transport");
  EXPECT_EQ(r.roudi_wedged, "");
  // Nothing publishes MotorStates any more; the supervisor's loop goes on, notices and reports safe, and a
  // new observer sees that.
  for (const std::string& out : {r.status_500ms, r.status_2500ms}) {
    EXPECT_NE(out.find("no MotorStates"), std::string::npos) << out;
    EXPECT_NE(out.find("supervisor: safe"), std::string::npos) << out;
  }
  EXPECT_EQ(r.observed_states, 0u);
}

// ---------------------------------------------------------------------------------------------------------
// When RouDi does wedge (here forced: publishers that spend their time inside a publish are SIGKILLed, each
// followed by a subscriber on its topic, until one died holding its port's lock), `focrt launch` notices
// within its watchdog's 2 s, says so, ends RouDi, stops every process through its own shutdown (motors
// stopped) and exits 4. Without the test's own runtime: the launcher starts and watches its own RouDi.
TEST(StackWedge, LauncherStopsTheStackAndExitsFourWhenRoudiWedges) {
  ASSERT_TRUE(wait_no_roudi());
  TempDeployment dep("sim_leg.yaml", test_tuning);
  const std::string logs = make_log_dir();
  Launch l(dep.path, logs);
  ASSERT_TRUE(l.wait_started(4)) << l.stderr_text();
  std::this_thread::sleep_for(1s);
  const auto pids = l.pids();
  std::optional<int> launcher;
  std::chrono::steady_clock::time_point wedged_at;
  for (int i = 0; i < 12 && !launcher; ++i) {
    focrt::stack_tools::ProcessGroup peers;
    const std::string topic = "wedge" + std::to_string(i);
    ASSERT_TRUE(peers.start({"storm", FOCRT_IPC_PEER, {"storm", topic, "4"}, logs + "/storm.log", {}}).ok());
    std::this_thread::sleep_for(300ms);
    ::kill(peers.pid_of("storm"), SIGKILL);
    poll_until([&] { return !peers.reap().empty(); }, 2s);
    wedged_at = std::chrono::steady_clock::now();
    ASSERT_TRUE(peers.start({"late", FOCRT_IPC_PEER, {"receive", topic, "1"}, logs + "/late.log", {}}).ok());
    launcher = l.wait(3s);  // watchdog 2 s, stop well under 1 s
    peers.stop_all(std::chrono::milliseconds(500));
  }
  ASSERT_TRUE(launcher) << "RouDi never wedged, or the launcher did not notice:\n" << l.stderr_text();
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wedged_at).count();
  std::printf("launcher ended %.2f s after the subscriber that wedged RouDi\n", stop_s);
  EXPECT_TRUE(WIFEXITED(*launcher) && WEXITSTATUS(*launcher) == 4) << l.stderr_text();
  EXPECT_NE(l.stderr_text().find("is wedged"), std::string::npos) << l.stderr_text();
  for (const auto& [name, pid] : pids) EXPECT_TRUE(process_gone(pid)) << name;
  EXPECT_FALSE(focrt::ipc::roudi_running());
  // Every process ended through its own shutdown, none by SIGKILL: the transport stopped the motors.
  EXPECT_EQ(l.stderr_text().find("killed by signal"), std::string::npos) << l.stderr_text();
  EXPECT_NE(l.log("focrt-can-transport").find("stopped 2/2 motors"), std::string::npos)
      << l.log("focrt-can-transport");
  focrt::ipc::remove_stale_observer_rings();  // rings of the killed storm publishers
  std::system(("rm -rf '" + logs + "'").c_str());
}

// ---------------------------------------------------------------------------------------------------------
// Without the test's own iceoryx runtime: the launcher starts and stops its own RouDi.
TEST(StackLifecycle, SigtermStopsEverythingAndLeavesNothingBehindAndLoopsAllocateNothing) {
  ASSERT_TRUE(wait_no_roudi());
  TempDeployment dep("sim_leg.yaml", test_tuning);
  const auto shm_before = dir_entries("/dev/shm");
  const std::string logs = make_log_dir();
  std::map<std::string, pid_t> pids;
  std::map<std::string, std::string> rt_logs;  // every RT process's log
  std::string launch_err;
  {
    Launch l(dep.path, logs);
    ASSERT_TRUE(l.wait_started(4)) << l.stderr_text();
    std::this_thread::sleep_for(4s);
    pids = l.pids();
    const auto status = l.stop();
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << l.stderr_text();
    for (const char* p : {"focrt-motor-sim", "focrt-can-transport", "focrt-supervisor", "focrt-impedance"})
      rt_logs[p] = l.log(p);
    launch_err = l.stderr_text();
  }
  for (const auto& [name, pid] : pids)
    EXPECT_TRUE(process_gone(pid)) << name << " (pid " << pid << ") is still there";
  EXPECT_FALSE(focrt::ipc::roudi_running());
  std::set<std::string> leaked;
  for (const auto& e : dir_entries("/dev/shm")) {
    if (!shm_before.count(e) &&
        (e.find("iceoryx") != std::string::npos || e.find("focrt") != std::string::npos ||
         e.find("leg") != std::string::npos)) {
      leaked.insert(e);
    }
  }
  EXPECT_TRUE(leaked.empty()) << "left in /dev/shm: " << *leaked.begin();
  struct stat st {};
  EXPECT_NE(::stat(focrt::ipc::kRoudiSocketPath, &st), 0) << "RouDi's socket is still there";
  for (const char* app : {"focrt-supervisor-leg", "focrt-impedance-leg"}) {
    EXPECT_NE(::stat((std::string("/tmp/") + app).c_str(), &st), 0) << app << "'s socket is still there";
  }
  // The RT loops' allocation counts after activation (stack_tools/loop_report.hpp exit lines), for every RT
  // process; motor-sim's count includes its bus receiver threads.
  for (const auto& [name, log] : rt_logs) {
    const std::regex re(name + ": exit: .*loop_allocations=(-?\\d+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, re)) << name << ":\n" << log;
    EXPECT_EQ(m[1], "0") << name << ":\n" << log;
  }
  std::system(("rm -rf '" + logs + "'").c_str());
}

TEST(StackLifecycle, RoudiNotRunningGivesAClearErrorWithinSeconds) {
  ASSERT_TRUE(wait_no_roudi());
  const std::string logs = make_log_dir();
  focrt::stack_tools::ProcessGroup g;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(g.start({"focrt-supervisor",
                       FOCRT_APPS_DIR "/focrt-supervisor/focrt-supervisor",
                       {"--deployment", FOCRT_CONFIG_DIR "/sim_leg.yaml"},
                       logs + "/sup.log",
                       {}})
                  .ok());
  std::vector<focrt::stack_tools::ProcessGroup::Exit> exits;
  poll_until([&] { return !(exits = g.reap()).empty(); }, 10s);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_TRUE(WIFEXITED(exits[0].wait_status) && WEXITSTATUS(exits[0].wait_status) != 0);
  EXPECT_LT(s, 5.0);
  const std::string text = read_file(logs + "/sup.log");
  EXPECT_NE(text.find("RouDi"), std::string::npos) << text;
  EXPECT_NE(text.find("iox-roudi -c"), std::string::npos) << text;
  std::system(("rm -rf '" + logs + "'").c_str());
}

// Each bad deployment: exit status 2, one message naming file:line and the key, nothing started.
struct BadCase {
  const char* name;
  const char* from;
  const char* to;
  const char* key;
};

class BadDeployment : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadDeployment, LaunchNamesFileLineAndKeyAndStartsNothing) {
  ASSERT_TRUE(wait_no_roudi());
  const BadCase& c = GetParam();
  TempDeployment dep("sim_leg.yaml", [&](std::string y) { return replace(y, c.from, c.to); });
  const auto shm_before = dir_entries("/dev/shm");
  const std::string logs = make_log_dir();
  Launch l(dep.path, logs);
  const auto status = l.wait(20s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2);
  const std::string err = l.stderr_text();
  const std::regex loc(dep.path + ":(\\d+):(\\d+): ");
  EXPECT_TRUE(std::regex_search(err, loc)) << err;
  EXPECT_NE(err.find(c.key), std::string::npos) << err;
  EXPECT_NE(err.find("nothing started"), std::string::npos) << err;
  EXPECT_TRUE(l.pids().empty());
  EXPECT_FALSE(focrt::ipc::roudi_running());
  for (const auto& e : dir_entries("/dev/shm")) EXPECT_TRUE(shm_before.count(e)) << "new in /dev/shm: " << e;
  std::system(("rm -rf '" + logs + "'").c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Stack, BadDeployment,
    ::testing::Values(BadCase{"WrongType", "gear_ratio: 1.0", "gear_ratio: abc", "motors[0].gear_ratio"},
                      BadCase{"OutOfRange", "torque_limit_Nm: 1.5", "torque_limit_Nm: 9000",
                              "motors[0].torque_limit_Nm"},
                      BadCase{"UnknownKey", "gear_ratio: 1.0", "gear_ration: 1.0", "gear_ration"},
                      BadCase{"DuplicateMotorId", "  - id: 2", "  - id: 1", "motors[1].id"}),
    [](const ::testing::TestParamInfo<BadCase>& p) { return std::string(p.param.name); });

TEST(StackLifecycle, MissingDeploymentFileNamesTheFileAndStartsNothing) {
  ASSERT_TRUE(wait_no_roudi());
  const std::string logs = make_log_dir();
  Launch l("/tmp/focrt-no-such-deployment.yaml", logs);
  const auto status = l.wait(20s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2);
  const std::string err = l.stderr_text();
  EXPECT_NE(err.find("/tmp/focrt-no-such-deployment.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("nothing started"), std::string::npos) << err;
  EXPECT_FALSE(focrt::ipc::roudi_running());
  std::system(("rm -rf '" + logs + "'").c_str());
}
