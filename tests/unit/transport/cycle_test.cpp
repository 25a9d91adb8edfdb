// TransportCycle against real simulated controllers (libs/sim SimRig: SIL firmware + register server +
// plant) on an in-process SimBus, all in one thread and in simulated time: each cycle the transport sends,
// the controllers serve what they received, the transport collects, then the rig advances 1 ms.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "focrt/can/sim_bus.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/rt/alloc_guard.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/sim/sim_rig.hpp"
#include "focrt/transport/cycle.hpp"

namespace ft = focrt::transport;
namespace fi = focrt::interfaces;
namespace fs = focrt::sim;
using focrt::rt::now_ns;

namespace {

std::string unique_bus() {
  static std::atomic<int> n{0};
  return "appsa-ut-" + std::to_string(getpid()) + "-" + std::to_string(n++);
}

// One bus; the rig simulates `sim_ids` (each with `mapping`), the transport expects `transport_ids`.
class Robot {
 public:
  Robot(std::vector<std::uint8_t> sim_ids, std::vector<std::uint8_t> transport_ids, ft::JointMapping mapping,
        ft::TransportOptions opt = {}) {
    const std::string name = unique_bus();
    auto h = focrt::can::SimBus::create(name);
    auto d = focrt::can::SimBus::open(name);
    EXPECT_TRUE(h.bus && d.bus) << h.error << d.error;
    host_ = std::move(h.bus);
    device_ = std::move(d.bus);
    fs::SimRigConfig rc;
    for (const auto id : sim_ids) {
      fs::SimMotor m;
      m.id = id;
      m.direction = mapping.direction;
      m.gear_ratio = mapping.gear_ratio;
      m.params = focrt::motor::x4114_class<float>();
      rc.motors.push_back(m);
    }
    auto rig = fs::SimRig::create(rc);
    EXPECT_TRUE(rig.ok()) << rig.error();
    rig_ = std::move(rig.value());
    std::vector<ft::TransportMotor> tm;
    for (const auto id : transport_ids) tm.push_back({id, 0, mapping});
    auto t = ft::TransportCycle::create(tm, {host_.get()}, opt);
    EXPECT_TRUE(t.ok()) << t.error();
    t_.emplace(std::move(t.value()));
  }

  // The controllers' main loops: serve every frame on the bus now.
  void serve() {
    focrt::can::Received r;
    while (device_->receive(r, std::chrono::nanoseconds(0)) == focrt::can::Status::kOk) {
      rig_->on_frame(0, r.frame, [&](const focrt::can::Frame& f) { (void)device_->send(f); });
    }
  }

  // One robot cycle; `cmd` (if given) is offered as a new sample first.
  const fi::MotorStates& cycle(const fi::MotorCommands* cmd = nullptr) {
    if (cmd != nullptr) t_->offer_commands(*cmd);
    t_->begin_cycle(now_ns());
    serve();
    t_->collect_replies(now_ns() + 2'000'000);
    t_->finish_cycle(states_, now_ns());
    rig_->run_periods(rig_->periods_per_ms());
    return states_;
  }

  // A fresh MotorCommands sample (new seq, published now) with one command.
  fi::MotorCommands sample(const fi::MotorCommand& c) {
    fi::MotorCommands m;
    m.motor_count = 1;
    m.seq = ++seq_;
    m.publish_time_ns = now_ns();
    m.motors[0] = c;
    return m;
  }

  // Runs the diagnostic exchange to completion (serving between the tunnel frames).
  fi::DiagnosticReply diagnose(std::uint8_t id, const std::string& line) {
    fi::DiagnosticRequest q;
    q.motor_id = id;
    q.seq = ++seq_;
    EXPECT_TRUE(fi::set_request_text(q, line));
    EXPECT_TRUE(t_->start_diagnostic(q, now_ns()));
    fi::DiagnosticReply r;
    for (int i = 0; i < 100; ++i) {
      if (t_->diagnostic_step(now_ns(), now_ns()) && t_->take_diagnostic_reply(r)) return r;
      serve();
      if (t_->diagnostic_step(now_ns(), now_ns() + 5'000'000) && t_->take_diagnostic_reply(r)) return r;
    }
    ADD_FAILURE() << "no diagnostic reply";
    return r;
  }

  ft::TransportCycle& transport() { return *t_; }
  fs::SimRig& rig() { return *rig_; }
  const fi::MotorStates& states() const { return states_; }

 private:
  std::unique_ptr<focrt::can::SimBus> host_;
  std::unique_ptr<focrt::can::SimBus> device_;
  std::unique_ptr<fs::SimRig> rig_;
  std::optional<ft::TransportCycle> t_;
  fi::MotorStates states_{};
  std::uint64_t seq_ = 0;
};

fi::MotorCommand hold(std::uint8_t id, double position_rad, double timeout_s = 0.1) {
  fi::MotorCommand c;
  c.id = id;
  c.mode = fi::MotorMode::kPosition;
  c.position_rad = position_rad;
  c.kp_scale = 1.0;
  c.kd_scale = 1.0;
  c.max_torque_Nm = 0.5;
  c.watchdog_timeout_s = timeout_s;
  return c;
}

}  // namespace

TEST(TransportCycle, PositionCommandMovesTheRotorToTheJointTargetThroughGearAndDirection) {
  const ft::JointMapping m{-1, 2.0};
  Robot robot({1}, {1}, m);
  const double target_rad = 0.3;
  for (int k = 0; k < 600; ++k) {
    const auto s = robot.sample(hold(1, target_rad));
    robot.cycle(&s);
  }
  // The rotor (truth) sits at direction·gear·q, in revolutions.
  const double rotor_rev = robot.rig().controller(0).sil().true_position_rev();
  EXPECT_NEAR(rotor_rev, -2.0 * target_rad / (2.0 * std::numbers::pi), 0.003);
  const fi::MotorState& st = robot.states().motors[0];
  EXPECT_EQ(st.mode, fi::MotorMode::kPosition);
  EXPECT_NEAR(st.position_rad, target_rad, 0.01);
  EXPECT_EQ(st.stale, 0);
}

TEST(TransportCycle, ReportedVelocityAndTorqueAreJointQuantities) {
  const ft::JointMapping m{-1, 3.0};
  Robot robot({1}, {1}, m);
  fi::MotorCommand c;
  c.id = 1;
  c.mode = fi::MotorMode::kCurrent;
  c.q_current_A = 2.0;
  for (int k = 0; k < 30; ++k) {
    const auto s = robot.sample(c);
    robot.cycle(&s);
  }
  // What the firmware itself reported at the instant it answered (its own units: rev/s and N m at the rotor).
  robot.transport().begin_cycle(now_ns());
  robot.serve();
  const auto fw = robot.rig().controller(0).status();
  const double rotor_rev_s = static_cast<double>(fw.velocity_rev_s);
  robot.transport().collect_replies(now_ns() + 2'000'000);
  fi::MotorStates out;
  robot.transport().finish_cycle(out, now_ns());
  const auto p = focrt::motor::x4114_class<double>();
  const double kt = 1.5 * p.pole_pairs * p.flux_linkage_Wb;  // N m/A on i_q
  const double joint_rad_s = -rotor_rev_s * 2.0 * std::numbers::pi / 3.0;
  ASSERT_GT(std::fabs(joint_rad_s), 1.0);  // it is turning
  EXPECT_NEAR(out.motors[0].velocity_rad_s, joint_rad_s, 2.5e-4 * 2.0 * std::numbers::pi / 3.0);  // 1 LSB
  // τ_joint = direction · gear · Kt · iq, within the int16 torque LSB (0.01 N m at the rotor) and the
  // current loop's ripple.
  EXPECT_NEAR(out.motors[0].torque_Nm, -3.0 * static_cast<double>(fw.torque_Nm), 3.0 * 0.005 + 1e-9);
  EXPECT_NEAR(out.motors[0].torque_Nm, -3.0 * kt * 2.0, 0.03);
  EXPECT_NEAR(out.motors[0].q_current_A, 2.0, 0.15);
}

TEST(TransportCycle, MotorThatNeverAnswersIsStaleAfterNMisses) {
  ft::TransportOptions o;
  o.stale_after_misses = 3;
  Robot robot({1}, {1, 5}, {1, 1.0}, o);  // motor 5 is not on the bus
  for (int k = 1; k <= 2; ++k) {
    const auto& s = robot.cycle();
    EXPECT_EQ(s.motors[1].consecutive_missed_replies, static_cast<std::uint32_t>(k));
    EXPECT_EQ(s.motors[1].stale, 0) << "cycle " << k;
  }
  const auto& s = robot.cycle();
  EXPECT_EQ(s.motors[1].stale, 1);
  EXPECT_EQ(s.motors[1].id, 5);
  EXPECT_EQ(s.motors[0].stale, 0);
  EXPECT_EQ(s.motors[0].consecutive_missed_replies, 0u);
  EXPECT_EQ(s.seq, 2u);
}

TEST(TransportCycle, EachCommandSampleIsSentOnceThenTheCycleIsQueryOnly) {
  Robot robot({1}, {1}, {1, 1.0});
  const auto s = robot.sample(hold(1, 0.0));
  robot.cycle(&s);
  robot.cycle(&s);  // the same sample offered again (a supervisor that missed a cycle)
  robot.cycle();
  EXPECT_EQ(robot.transport().counters().command_frames, 1u);
  EXPECT_EQ(robot.transport().counters().query_only_frames, 2u);
}

TEST(TransportCycle, CommandsOlderThanTheBoundAreNotSent) {
  ft::TransportOptions o;
  o.command_max_age_ns = 2'000'000;
  Robot robot({1}, {1}, {1, 1.0}, o);
  auto s = robot.sample(hold(1, 0.0));
  s.publish_time_ns = now_ns() - 10'000'000;
  robot.cycle(&s);
  EXPECT_EQ(robot.transport().counters().command_frames, 0u);
  EXPECT_EQ(robot.transport().counters().commands_too_old, 1u);
  EXPECT_EQ(robot.states().motors[0].mode, fi::MotorMode::kStopped);
}

TEST(TransportCycle, WithoutNewCommandsTheFirmwareWatchdogStopsTheMotorWithinTimeoutPlusOneCycle) {
  Robot robot({1}, {1}, {1, 1.0});
  constexpr double kTimeout_s = 0.05;
  double last_command_s = 0.0;
  for (int k = 0; k < 20; ++k) {
    const auto s = robot.sample(hold(1, 0.0, kTimeout_s));
    last_command_s = robot.rig().time_s();  // served this cycle, before the rig advances
    robot.cycle(&s);
    // The reply leaves before the ISR has taken the command, so the mode shows from the next cycle on.
    if (k > 0) {
      ASSERT_EQ(robot.states().motors[0].mode, fi::MotorMode::kPosition);
    }
  }
  // The supervisor is gone: only queries from now on.
  double timeout_seen_s = -1.0;
  for (int k = 0; k < 200 && timeout_seen_s < 0.0; ++k) {
    const double t = robot.rig().time_s();  // the query of this cycle is served at this simulated time
    if (robot.cycle().motors[0].mode == fi::MotorMode::kPositionTimeout) timeout_seen_s = t;
  }
  ASSERT_GE(timeout_seen_s, 0.0) << "the watchdog never expired";
  const double elapsed = timeout_seen_s - last_command_s;
  EXPECT_GE(elapsed, kTimeout_s - 25e-6);
  EXPECT_LE(elapsed, kTimeout_s + 0.001 + 1e-6);  // timeout + one cycle
}

TEST(TransportCycle, StopAllLeavesEveryMotorStopped) {
  Robot robot({1, 2}, {1, 2}, {1, 1.0});
  fi::MotorCommands m;
  m.motor_count = 2;
  m.seq = 1;
  m.publish_time_ns = now_ns();
  m.motors[0] = hold(1, 0.2);
  m.motors[1] = hold(2, -0.2);
  robot.cycle(&m);
  robot.cycle();
  ASSERT_EQ(robot.states().motors[1].mode, fi::MotorMode::kPosition);
  EXPECT_EQ(robot.transport().send_stop_all(), 2u);
  robot.serve();
  robot.rig().run_periods(2);  // the ISR takes the command at its next period
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(robot.rig().controller(i).status().mode, focrt::fw::Mode::kStopped);
  }
}

TEST(TransportCycle, DiagnosticConfSetThenGetRoundTripsThroughTheTunnel) {
  Robot robot({4}, {4}, {1, 1.0});
  const auto set = robot.diagnose(4, "conf set servo.pid_position.kp 3.5");
  EXPECT_EQ(set.result, fi::DiagnosticResult::kOk);
  EXPECT_EQ(set.ok, 1);
  EXPECT_EQ(set.text_view(), "OK\r\n");
  EXPECT_EQ(set.motor_id, 4);
  const auto get = robot.diagnose(4, "conf get servo.pid_position.kp");
  EXPECT_EQ(get.result, fi::DiagnosticResult::kOk);
  EXPECT_NEAR(std::stod(std::string(get.text_view())), 3.5, 1e-6) << get.text_view();
  EXPECT_FLOAT_EQ(robot.rig().controller(0).sil().servo().config().pid_position_kp_Nm_rev, 3.5f);
}

TEST(TransportCycle, DiagnosticControllerErrorIsReportedAsSuch) {
  Robot robot({4}, {4}, {1, 1.0});
  const auto r = robot.diagnose(4, "conf get servo.no_such_key");
  EXPECT_EQ(r.result, fi::DiagnosticResult::kControllerError);
  EXPECT_EQ(r.ok, 0);
  EXPECT_NE(r.text_view().find("ERR"), std::string_view::npos);
}

TEST(TransportCycle, DiagnosticForAnUnknownMotorCompletesAtOnce) {
  Robot robot({4}, {4}, {1, 1.0});
  fi::DiagnosticRequest q;
  q.motor_id = 9;
  q.seq = 77;
  ASSERT_TRUE(fi::set_request_text(q, "conf get servo.max_current_A"));
  ASSERT_TRUE(robot.transport().start_diagnostic(q, now_ns()));
  fi::DiagnosticReply r;
  ASSERT_TRUE(robot.transport().diagnostic_step(now_ns(), now_ns()));
  ASSERT_TRUE(robot.transport().take_diagnostic_reply(r));
  EXPECT_EQ(r.result, fi::DiagnosticResult::kUnknownMotor);
  EXPECT_EQ(r.seq, 77u);
}

TEST(TransportCycle, DiagnosticTimesOutWhenTheControllerIsSilent) {
  ft::TransportOptions o;
  o.diagnostic_timeout_ns = 20'000'000;
  o.diagnostic_frame_timeout_ns = 5'000'000;
  Robot robot({4}, {4, 6}, {1, 1.0}, o);  // 6 is expected but absent
  fi::DiagnosticRequest q;
  q.motor_id = 6;
  ASSERT_TRUE(fi::set_request_text(q, "conf get servo.max_current_A"));
  ASSERT_TRUE(robot.transport().start_diagnostic(q, now_ns()));
  fi::DiagnosticReply r;
  bool done = false;
  const std::int64_t end = now_ns() + 2'000'000'000;
  while (!done && now_ns() < end) {
    done = robot.transport().diagnostic_step(now_ns(), now_ns() + 2'000'000) &&
           robot.transport().take_diagnostic_reply(r);
  }
  ASSERT_TRUE(done);
  EXPECT_EQ(r.result, fi::DiagnosticResult::kTimeout);
}

TEST(TransportCycle, CycleAndDiagnosticStepsAllocateNothingAfterCreate) {
  Robot robot({1, 2}, {1, 2}, {1, 1.0});
  auto& t = robot.transport();
  fi::MotorCommands m;
  m.motor_count = 2;
  m.motors[0] = hold(1, 0.1);
  m.motors[1] = hold(2, 0.1);
  fi::MotorStates out;
  fi::DiagnosticRequest q;
  q.motor_id = 2;
  ASSERT_TRUE(fi::set_request_text(q, "conf get servo.max_current_A"));
  fi::DiagnosticReply r;
  robot.cycle();  // warm-up
  focrt::rt::AllocationGuard guard;
  std::uint64_t transport_allocations = 0;
  auto counted = [&](auto&& f) {
    const std::uint64_t before = guard.allocations();
    f();
    transport_allocations += guard.allocations() - before;
  };
  for (int k = 0; k < 50; ++k) {
    m.seq = static_cast<std::uint64_t>(k + 1);
    m.publish_time_ns = now_ns();
    counted([&] { t.offer_commands(m); });
    counted([&] { t.begin_cycle(now_ns()); });
    robot.serve();
    counted([&] { t.collect_replies(now_ns() + 2'000'000); });
    counted([&] { t.finish_cycle(out, now_ns()); });
    counted([&] {
      if (!t.diagnostic_active()) (void)t.start_diagnostic(q, now_ns());
      if (t.diagnostic_step(now_ns(), now_ns())) (void)t.take_diagnostic_reply(r);
    });
    robot.serve();
    counted([&] {
      if (t.diagnostic_step(now_ns(), now_ns() + 1'000'000)) (void)t.take_diagnostic_reply(r);
    });
    robot.rig().run_periods(40);
  }
  EXPECT_EQ(transport_allocations, 0u);
  EXPECT_GT(t.counters().diagnostic_frames, 10u);
  EXPECT_EQ(t.counters().missed_replies, 0u);
}

TEST(TransportCycle, MotorsOnTwoBusesAllAnswerInOneCycleAndEachGetsItsOwnCommand) {
  std::vector<std::unique_ptr<focrt::can::SimBus>> host, device;
  for (int b = 0; b < 2; ++b) {
    const std::string name = unique_bus();
    auto h = focrt::can::SimBus::create(name);
    auto d = focrt::can::SimBus::open(name);
    ASSERT_TRUE(h.bus && d.bus);
    host.push_back(std::move(h.bus));
    device.push_back(std::move(d.bus));
  }
  fs::SimRigConfig rc;
  rc.bus_count = 2;
  std::vector<ft::TransportMotor> tm;
  for (std::uint8_t id = 1; id <= 4; ++id) {
    fs::SimMotor m;
    m.id = id;
    m.bus = id <= 2 ? 0 : 1;
    m.params = focrt::motor::x4114_class<float>();
    rc.motors.push_back(m);
    tm.push_back({id, m.bus, {1, 1.0}});
  }
  auto rig = fs::SimRig::create(rc);
  ASSERT_TRUE(rig.ok());
  auto t = ft::TransportCycle::create(tm, {host[0].get(), host[1].get()}, {});
  ASSERT_TRUE(t.ok()) << t.error();
  auto serve = [&] {
    for (std::size_t b = 0; b < 2; ++b) {
      focrt::can::Received r;
      while (device[b]->receive(r, std::chrono::nanoseconds(0)) == focrt::can::Status::kOk) {
        rig.value()->on_frame(b, r.frame, [&](const focrt::can::Frame& f) { (void)device[b]->send(f); });
      }
    }
  };
  fi::MotorCommands m;
  m.motor_count = 4;
  for (std::uint8_t i = 0; i < 4; ++i) m.motors[i] = hold(static_cast<std::uint8_t>(4 - i), 0.1 * (4 - i));
  fi::MotorStates out;
  for (int k = 0; k < 400; ++k) {
    m.seq = static_cast<std::uint64_t>(k + 1);
    m.publish_time_ns = now_ns();
    t->offer_commands(m);
    t->begin_cycle(now_ns());
    serve();
    EXPECT_TRUE(t->collect_replies(now_ns() + 2'000'000));
    t->finish_cycle(out, now_ns());
    rig.value()->run_periods(40);
  }
  ASSERT_EQ(out.motor_count, 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(out.motors[i].id, i + 1);  // deployment order, whatever the command order
    EXPECT_EQ(out.motors[i].stale, 0);
    EXPECT_NEAR(out.motors[i].position_rad, 0.1 * static_cast<double>(i + 1), 0.01) << "motor " << i + 1;
  }
  EXPECT_EQ(t->counters().missed_replies, 0u);
}

TEST(TransportCycle, ReplyDeadlineCountsFromTheSendButEndsBeforeTheNextRelease) {
  // Period 1 ms, budget 0.6 ms, never past 0.9 ms after the release.
  EXPECT_EQ(ft::reply_deadline_ns(0, 10'000, 600'000, 900'000), 610'000);   // on time: budget from the send
  EXPECT_EQ(ft::reply_deadline_ns(0, 250'000, 600'000, 900'000), 850'000);  // woke 250 us late: still 600 us
  EXPECT_EQ(ft::reply_deadline_ns(0, 500'000, 600'000, 900'000), 900'000);  // very late: capped
}
