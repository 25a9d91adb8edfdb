#include "focrt/stack_tools/stack_probe.hpp"

#include <cmath>
#include <optional>

#include "focrt/ipc/observer_ring.hpp"
#include "focrt/robot/impedance.hpp"
#include "focrt/robot/leg.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/process_table.hpp"

namespace focrt::stack_tools {

namespace {
constexpr std::size_t kRing = 4096;
}  // namespace

struct StackProbe::Impl {
  explicit Impl(const config::Deployment& deployment) : d(deployment) {}
  config::Deployment d;
  // Observer rings (ipc/observer_ring.hpp): the probe reads them and holds nothing of the RT processes',
  // so it cannot disturb them however it ends. They attach when their writers appear.
  ipc::ObserverReader<interfaces::MotorStates> states{d.robot};
  ipc::ObserverReader<interfaces::MotorCommands> commands{d.robot};
  ipc::ObserverReader<interfaces::SupervisorStatus> status{d.robot, "", 1};
  std::vector<ipc::ObserverReader<interfaces::LoopStats>> loop_stats;
  std::array<std::uint64_t, kRing> ring_seq{};
  std::array<std::int64_t, kRing> ring_pub{};
  std::array<std::uint8_t, kRing> ring_answered{};
  ProbeSummary sum;
  double sq_sum = 0.0;
  std::int64_t first_states_ns = 0, last_states_ns = 0;
  std::int64_t running_since_sample_ns = 0;
  bool running_seen = false;
  std::uint64_t prev_poll_states = 0;
  std::int64_t prev_poll_ns = 0;
  double recent_rate = 0.0;
  robot::LegModel leg;
  bool cartesian = false;
};

rt::Result<StackProbe> StackProbe::create(const config::Deployment& d) {
  auto impl = std::make_unique<Impl>(d);
  // Every process of the table that publishes LoopStats (not RouDi, not focrt-telemetry itself).
  for (const auto& p : rt::kProcessTable) {
    if (p.name == "iox-roudi" || p.name == "focrt-telemetry") continue;
    impl->loop_stats.emplace_back(d.robot, p.name, 1);
  }
  impl->cartesian = d.controller.type == config::ControllerType::kCartesian && d.motors.size() == 2;
  impl->leg = robot::controller_leg_model(d);
  impl->ring_seq.fill(~0ull);
  return StackProbe(std::move(impl));
}

StackProbe::StackProbe(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StackProbe::StackProbe(StackProbe&&) noexcept = default;
StackProbe& StackProbe::operator=(StackProbe&&) noexcept = default;
StackProbe::~StackProbe() = default;

void StackProbe::poll() {
  Impl& p = *impl_;
  p.states.refresh();
  p.commands.refresh();
  p.status.refresh();
  for (auto& l : p.loop_stats) l.refresh();
  // Status first: whether the supervisor is running decides which commands are "vetted".
  if (p.status.take_latest(p.sum.supervisor) > 0) p.sum.have_supervisor = true;
  const bool running =
      p.sum.have_supervisor && p.sum.supervisor.state == interfaces::SupervisorState::kRunning;
  interfaces::MotorStates ms;
  while (p.states.take(ms)) {
    ++p.sum.states;
    if (p.first_states_ns == 0) p.first_states_ns = ms.publish_time_ns;
    p.last_states_ns = ms.publish_time_ns;
    const std::size_t k = ms.seq % kRing;
    p.ring_seq[k] = ms.seq;
    p.ring_pub[k] = ms.publish_time_ns;
    p.ring_answered[k] = 0;
    p.sum.last_states = ms;
    if (running && !p.running_seen) {
      p.running_seen = true;
      p.running_since_sample_ns = ms.sample_time_ns;
    }
    if (p.cartesian && p.running_seen &&
        ms.sample_time_ns - p.running_since_sample_ns >
            static_cast<std::int64_t>((robot::kStartupMoveS + kTrackingSettleS) * 1e9)) {
      robot::Vec2 q;
      bool ok = true;
      for (std::size_t i = 0; i < 2; ++i) {
        const interfaces::MotorState* s = nullptr;
        for (std::size_t j = 0; j < ms.motor_count && j < interfaces::kMaxMotors; ++j) {
          if (ms.motors[j].id == p.d.motors[i].id) s = &ms.motors[j];
        }
        if (s == nullptr || s->stale) {
          ok = false;
          break;
        }
        q(static_cast<Eigen::Index>(i)) = s->position_rad;  // MotorStates are in joint units
      }
      if (ok) {
        const robot::FootReference ref = robot::foot_reference(p.d.controller.cartesian.trajectory,
                                                               static_cast<double>(ms.sample_time_ns) * 1e-9);
        const double e = (robot::leg_foot_position(p.leg, q) - ref.position_m).norm();
        ++p.sum.tracking_samples;
        p.sq_sum += e * e;
        p.sum.tracking_max_m = std::max(p.sum.tracking_max_m, e);
        p.sum.tracking_rms_m = std::sqrt(p.sq_sum / static_cast<double>(p.sum.tracking_samples));
      }
    }
  }
  p.sum.states_gaps = p.states.lost();
  interfaces::MotorCommands mc;
  while (p.commands.take(mc)) {
    if (!running) continue;
    const std::size_t k = mc.source_seq % kRing;
    if (p.ring_seq[k] != mc.source_seq || p.ring_answered[k]) continue;
    p.ring_answered[k] = 1;
    ++p.sum.vetted;
    p.sum.e2e.record(mc.publish_time_ns - p.ring_pub[k]);
  }
  for (auto& reader : p.loop_stats) {
    interfaces::LoopStats ls;
    if (reader.take_latest(ls) == 0) continue;
    bool replaced = false;
    for (auto& n : p.sum.loop_stats) {
      if (std::string(n.process.data()) == std::string(ls.process.data())) {
        n = ls;
        replaced = true;
      }
    }
    if (!replaced) p.sum.loop_stats.push_back(ls);
  }
  if (p.last_states_ns > p.first_states_ns && p.sum.states > 1) {
    p.sum.cycle_rate_hz = static_cast<double>(p.sum.states - 1) * 1e9 /
                          static_cast<double>(p.last_states_ns - p.first_states_ns);
  }
  const std::int64_t now = rt::now_ns();
  if (p.prev_poll_ns != 0 && now > p.prev_poll_ns) {
    p.recent_rate = static_cast<double>(p.sum.states - p.prev_poll_states) * 1e9 /
                    static_cast<double>(now - p.prev_poll_ns);
  }
  p.prev_poll_ns = now;
  p.prev_poll_states = p.sum.states;
}

const ProbeSummary& StackProbe::summary() const {
  return impl_->sum;
}

double StackProbe::recent_rate_hz() const {
  return impl_->recent_rate;
}

std::vector<double> StackProbe::joint_positions() const {
  const Impl& p = *impl_;
  std::vector<double> q;
  for (std::size_t i = 0; i < p.d.motors.size(); ++i) {
    double v = std::nan("");
    for (std::size_t j = 0; j < p.sum.last_states.motor_count && j < interfaces::kMaxMotors; ++j) {
      if (p.sum.last_states.motors[j].id == p.d.motors[i].id) {
        v = p.sum.last_states.motors[j].position_rad;
      }
    }
    q.push_back(v);
  }
  return q;
}

}  // namespace focrt::stack_tools
