#include "focrt/foc/field_weakening.hpp"

#include "foc_test_util.hpp"
#include "focrt/motor/pmsm.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(FieldWeakeningTest);

constexpr double kR = 0.1, kL = 30e-6, kLambda = 0.004, kTs = 25e-6;

template <typename T>
FieldWeakeningConfig<T> config() {
  FieldWeakeningConfig<T> c;
  c.enabled = true;
  c.voltage_threshold_ratio = T(0.95);
  c.gain_A_s = T(2e4);
  c.max_negative_id_A = T(8);
  c.max_current_A = T(10);
  c.ts_s = T(kTs);
  return c;
}

TYPED_TEST(FieldWeakeningTest, InactiveBelowThreshold) {
  using T = TypeParam;
  FieldWeakening<T> fw(config<T>());
  FieldWeakeningOutput<T> out;
  for (int i = 0; i < 1000; ++i) out = fw.isr_update(T(5), T(10));
  EXPECT_EQ(out.id_ref_A, T(0));
  EXPECT_FALSE(out.active);
  EXPECT_NEAR(current_circle_q_limit_A(T(10), out.id_ref_A), T(10), tol<T>());
}

TYPED_TEST(FieldWeakeningTest, DrivesIdNegativeAtIntegratorRateAboveThreshold) {
  using T = TypeParam;
  FieldWeakening<T> fw(config<T>());
  FieldWeakeningOutput<T> out;
  for (int i = 0; i < 100; ++i) out = fw.isr_update(T(10), T(10));
  // 100 steps of gain * Ts * (1 - 0.95).
  EXPECT_NEAR(out.id_ref_A, T(-100 * 2e4 * kTs * 0.05), 100 * tol<T>());
  EXPECT_TRUE(out.active);
}

TYPED_TEST(FieldWeakeningTest, BoundedByMaxNegativeId) {
  using T = TypeParam;
  FieldWeakening<T> fw(config<T>());
  FieldWeakeningOutput<T> out;
  for (int i = 0; i < 100000; ++i) out = fw.isr_update(T(10), T(10));
  EXPECT_EQ(out.id_ref_A, T(-8));
  EXPECT_NEAR(current_circle_q_limit_A(T(10), out.id_ref_A), T(6), 10 * tol<T>());  // sqrt(10^2 - 8^2)
}

TYPED_TEST(FieldWeakeningTest, BoundedByCurrentCircle) {
  using T = TypeParam;
  auto c = config<T>();
  c.max_negative_id_A = T(50);
  FieldWeakening<T> fw(c);
  FieldWeakeningOutput<T> out;
  for (int i = 0; i < 100000; ++i) out = fw.isr_update(T(10), T(10));
  EXPECT_EQ(out.id_ref_A, T(-10));
  EXPECT_EQ(current_circle_q_limit_A(T(10), out.id_ref_A), T(0));
}

TYPED_TEST(FieldWeakeningTest, ReleasesWhenDemandFalls) {
  using T = TypeParam;
  FieldWeakening<T> fw(config<T>());
  for (int i = 0; i < 1000; ++i) fw.isr_update(T(10), T(10));
  EXPECT_LT(fw.id_weakening_A(), T(0));
  FieldWeakeningOutput<T> out;
  for (int i = 0; i < 100000; ++i) out = fw.isr_update(T(2), T(10));
  EXPECT_EQ(out.id_ref_A, T(0));
  EXPECT_FALSE(out.active);
}

TYPED_TEST(FieldWeakeningTest, DisabledPassesCommandThrough) {
  using T = TypeParam;
  auto c = config<T>();
  c.enabled = false;
  FieldWeakening<T> fw(c);
  const auto out = fw.isr_update(T(10), T(10), T(-3));
  EXPECT_EQ(out.id_ref_A, T(-3));
  EXPECT_NEAR(current_circle_q_limit_A(T(10), out.id_ref_A), T(std::sqrt(91.0)), 10 * tol<T>());
}

// lambda_eff is the flux the q axis sees with a d-axis current: in steady state vq = R iq + w lambda_eff, so
// holding vd = R id and vq = w lambda_eff(id) on a motor spun at constant speed must settle at exactly that
// id with iq = 0. Checked on the RK4 PMSM plant of libs/motor (its own dq model, fed through the
// stationary frame at every RK4 stage), not against the formula. Built from the bare lambda instead, vq is
// w L |id| = 0.84 V too high and the current settles far from (id, 0), so the test tells the two apart.
TEST(FieldWeakeningPlant, LambdaEffectiveIsTheFluxTheMotorShowsAtThatId) {
  motor::MotorParams<double> p;
  p.resistance_ohm = kR;
  p.resistance_tempco_per_K = 0.0;
  p.ld_H = kL;
  p.lq_H = kL;
  p.flux_linkage_Wb = kLambda;
  p.pole_pairs = 7;
  p.inertia_kgm2 = 1e-4;
  const double w_mech = 200.0, w_e = w_mech * p.pole_pairs, id_target = -20.0;
  auto settle = [&](double flux_for_vq) {
    motor::Pmsm<double> m(p);
    m.lock_speed(w_mech);
    const double vd = kR * id_target, vq = w_e * flux_for_vq;
    auto voltage = [&](const motor::PmsmState<double>& x) {
      const double th = p.pole_pairs * x.theta_mech_rad;  // inverse Park at this RK4 stage's angle
      return motor::AlphaBeta<double>{vd * std::cos(th) - vq * std::sin(th),
                                      vd * std::sin(th) + vq * std::cos(th)};
    };
    for (int i = 0; i < 20000; ++i) m.substep(voltage, 0.0, 1e-6);  // 20 ms = 67 electrical time constants
    return m.state();
  };
  const auto s = settle(lambda_effective_Wb(kLambda, kL, id_target));
  EXPECT_NEAR(s.id_A, id_target, 0.01);
  EXPECT_NEAR(s.iq_A, 0.0, 0.01);
  const auto bare = settle(kLambda);  // ignoring the d-axis flux: the q-axis voltage is w L |id| too high
  EXPECT_GT(std::hypot(bare.id_A - id_target, bare.iq_A), 1.0);
}

// Steady-state dq model written out here.
double voltage_magnitude(double w, double id, double iq) {
  const double vd = kR * id - w * kL * iq;
  const double vq = kR * iq + w * (kLambda + kL * id);
  return std::hypot(vd, vq);
}

TYPED_TEST(FieldWeakeningTest, BaseSpeedPutsOperatingPointOnVoltageCircle) {
  using T = TypeParam;
  const double vmax = 12.0, iq = 10.0;
  const auto wb = base_speed_rad_s(T(vmax), T(kLambda), T(kL), T(kR), T(iq));
  ASSERT_TRUE(wb.has_value());
  EXPECT_NEAR(voltage_magnitude(double(*wb), 0.0, iq), vmax, 1e-4 * vmax);
}

TYPED_TEST(FieldWeakeningTest, RequiredIdPutsOperatingPointOnVoltageCircle) {
  using T = TypeParam;
  const double vmax = 12.0, iq = 10.0;
  const double wb = double(*base_speed_rad_s(T(vmax), T(kLambda), T(kL), T(kR), T(iq)));
  EXPECT_EQ(*required_id_for_speed_A(T(0.9 * wb), T(vmax), T(kLambda), T(kL), T(kR), T(iq)), T(0));
  const auto id = required_id_for_speed_A(T(1.3 * wb), T(vmax), T(kLambda), T(kL), T(kR), T(iq));
  ASSERT_TRUE(id.has_value());
  EXPECT_LT(*id, T(0));
  EXPECT_NEAR(voltage_magnitude(1.3 * wb, double(*id), iq), vmax, 1e-3 * vmax);
  // It is the least negative such id: a little less negative is outside the circle.
  EXPECT_GT(voltage_magnitude(1.3 * wb, double(*id) + 0.05, iq), vmax);
}

// Closing the law on the steady-state model (the current loop assumed to track id, iq exactly) at a speed
// above base: it settles where |V|/Vmax equals the threshold, i.e. at the id the analytic helper gives for
// threshold * Vmax.
TYPED_TEST(FieldWeakeningTest, SettlesOnThresholdOfVoltageCircleAboveBaseSpeed) {
  using T = TypeParam;
  const double vmax = 12.0, iq = 5.0;
  const double wb = double(*base_speed_rad_s(T(vmax), T(kLambda), T(kL), T(kR), T(iq)));
  const double w = 1.2 * wb;
  auto c = config<T>();
  c.max_negative_id_A = T(90);  // this small-L motor needs ~-28 A here
  c.max_current_A = T(100);
  FieldWeakening<T> fw(c);
  FieldWeakeningOutput<T> out = fw.isr_update(T(0), T(vmax));
  for (int i = 0; i < 200000; ++i) {
    out = fw.isr_update(T(voltage_magnitude(w, double(out.id_ref_A), iq)), T(vmax));
  }
  const double expected =
      double(*required_id_for_speed_A(T(w), T(0.95 * vmax), T(kLambda), T(kL), T(kR), T(iq)));
  EXPECT_NEAR(double(out.id_ref_A), expected, 0.01);
  EXPECT_NEAR(voltage_magnitude(w, double(out.id_ref_A), iq) / vmax, 0.95, 1e-3);
}

}  // namespace
}  // namespace focrt::foc
