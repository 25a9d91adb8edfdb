// transport_setup_from's check that the compact wire format (int16 at the rotor) carries every motor's
// position limits, velocity limit and torque limit through that motor's gear. The int16
// ranges come from moteus' published resolutions (position 0.0001 rev, velocity 0.00025 rev/s, torque
// 0.01 N.m per count), written out here rather than taken from focrt's register table.
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>

#include "focrt/transport/setup.hpp"

namespace ft = focrt::transport;
namespace fc = focrt::config;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInt16PositionRev = 32767 * 0.0001;    // 3.2767 rev
constexpr double kInt16VelocityRevS = 32767 * 0.00025;  // 8.19 rev/s
constexpr double kInt16TorqueNm = 32767 * 0.01;         // 327.67 N.m

fc::MotorConfig motor(double gear, double velocity_rad_s, double position_rad = 1.0, double torque_Nm = 1.0) {
  fc::MotorConfig m;
  m.id = 3;
  m.bus = "bus0";
  m.joint = "knee";
  m.gear_ratio = gear;
  m.velocity_limit_rad_s = velocity_rad_s;
  m.position_min_rad = -position_rad;
  m.position_max_rad = position_rad;
  m.torque_limit_Nm = torque_Nm;
  return m;
}

fc::Deployment deployment(const fc::MotorConfig& m) {
  fc::Deployment d;
  fc::BusConfig b;
  b.name = "bus0";
  d.buses.push_back(b);
  d.motors.push_back(m);
  return d;
}

}  // namespace

TEST(TransportSetup, CompactWireWhileInt16CarriesEveryRangeThroughTheGear) {
  // Just inside: the velocity limit that turns a 6:1 rotor at 99 % of the int16 range.
  const double v = 0.99 * kInt16VelocityRevS * kTwoPi / 6.0;
  const auto s = ft::transport_setup_from(deployment(motor(6.0, v)));
  ASSERT_TRUE(s) << s.error();
  EXPECT_TRUE(s->compact_range_problem.empty()) << s->compact_range_problem;
  EXPECT_EQ(s->options.wire.query.velocity, focrt::protocol::Resolution::kInt16);
}

TEST(TransportSetup, AGearedFastJointIsNamedAsBeyondTheCompactRange) {
  // 20 rad/s at 6:1 is 19.1 rev/s at the rotor: an int16 velocity reading would saturate at 8.19 rev/s.
  const auto s = ft::transport_setup_from(deployment(motor(6.0, 20.0)));
  ASSERT_TRUE(s) << s.error();
  const std::string& why = s->compact_range_problem;
  EXPECT_NE(why.find("motor 3 (knee)"), std::string::npos) << why;
  EXPECT_NE(why.find("velocity_limit_rad_s 20 is 19.1 rev/s"), std::string::npos) << why;
  EXPECT_NE(why.find("8.192 rev/s"), std::string::npos) << why;
}

TEST(TransportSetup, PositionAndTorqueRangesAreCheckedThroughTheGearToo) {
  // Position: 1.1 times the int16 range at the rotor of a 9:1 joint.
  const double p = 1.1 * kInt16PositionRev * kTwoPi / 9.0;
  EXPECT_NE(ft::compact_wire_range_problem(motor(9.0, 1.0, p)).find("position"), std::string::npos);
  EXPECT_TRUE(
      ft::compact_wire_range_problem(motor(9.0, 1.0, 0.9 * kInt16PositionRev * kTwoPi / 9.0)).empty());
  // Torque divides by the gear at the rotor: a direct-drive joint beyond 327.67 N.m needs more range.
  EXPECT_NE(ft::compact_wire_range_problem(motor(1.0, 1.0, 1.0, 1.01 * kInt16TorqueNm)).find("torque"),
            std::string::npos);
  EXPECT_TRUE(ft::compact_wire_range_problem(motor(6.0, 1.0, 1.0, 1.01 * kInt16TorqueNm)).empty());
  // A reversed joint (direction -1) has the same ranges; a negative gear is not a larger one.
  auto reversed = motor(6.0, 20.0);
  reversed.direction = -1.0;
  EXPECT_FALSE(ft::compact_wire_range_problem(reversed).empty());
}

// Every deployment shipped in config/ runs on the compact wire format as it is.
TEST(TransportSetup, EveryShippedDeploymentFitsTheCompactWireFormat) {
  int checked = 0;
  for (const auto& e : std::filesystem::directory_iterator(FOCRT_CONFIG_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    const auto d = fc::load_deployment(e.path().string());
    ASSERT_TRUE(d) << e.path() << ": " << d.error();
    const auto s = ft::transport_setup_from(*d);
    ASSERT_TRUE(s) << e.path() << ": " << s.error();
    EXPECT_TRUE(s->compact_range_problem.empty()) << e.path() << ": " << s->compact_range_problem;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}
