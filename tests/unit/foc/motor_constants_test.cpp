#include "focrt/foc/motor_constants.hpp"

#include <algorithm>

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(MotorConstantsTest);

constexpr int kPolePairs = 11;
constexpr double kLambda = 0.0035;  // Wb

// Power balance at Id = 0: electrical power (3/2) vq iq with vq = omega_e lambda (back-EMF only) must equal
// mechanical power tau * omega_m. The torque constant is what makes them equal.
TYPED_TEST(MotorConstantsTest, TorqueConstantBalancesElectricalAndMechanicalPower) {
  using T = TypeParam;
  const double omega_m = 100.0, iq = 4.0;
  const double p_elec = 1.5 * (kPolePairs * omega_m * kLambda) * iq;
  const double tau = static_cast<double>(torque_constant_Nm_A(kPolePairs, T(kLambda))) * iq;
  EXPECT_NEAR(tau * omega_m, p_elec, 1e-5 * p_elec);
}

// KV from its definition: spin at N rpm, sample the phase back-EMFs e_x = omega_e lambda cos(...), take the
// peak of e_a - e_b over a revolution; KV = N / that peak.
TYPED_TEST(MotorConstantsTest, KvIsRpmPerVoltOfLineToLinePeakBackEmf) {
  using T = TypeParam;
  const double rpm = 3000.0;
  const double omega_e = kPolePairs * rpm * 2.0 * test::kPiD / 60.0;
  double peak = 0.0;
  for (int k = 0; k < 36000; ++k) {
    const double th = k * 2.0 * test::kPiD / 36000.0;
    const double ea = omega_e * kLambda * std::cos(th);
    const double eb = omega_e * kLambda * std::cos(th - 2.0 * test::kPiD / 3.0);
    peak = std::max(peak, ea - eb);
  }
  const double kv = static_cast<double>(kv_from_flux_linkage(T(kLambda), kPolePairs));
  EXPECT_NEAR(kv, rpm / peak, 1e-5 * kv);
  const double ke = static_cast<double>(back_emf_constant_V_s_rad(kPolePairs, T(kLambda)));
  EXPECT_NEAR(ke * rpm * 2.0 * test::kPiD / 60.0, peak, 1e-5 * peak);
}

TYPED_TEST(MotorConstantsTest, FluxLinkageFromKvInvertsKvFromFluxLinkage) {
  using T = TypeParam;
  for (const double kv : {50.0, 340.0, 2300.0}) {
    const T lambda = flux_linkage_from_kv(T(kv), kPolePairs);
    EXPECT_NEAR(kv_from_flux_linkage(lambda, kPolePairs), T(kv), T(kv) * 10 * tol<T>());
  }
}

TYPED_TEST(MotorConstantsTest, TorqueConstantFromKvEqualsTorqueConstantFromFluxLinkage) {
  using T = TypeParam;
  const T kv = T(340);
  const T lambda = flux_linkage_from_kv(kv, kPolePairs);
  EXPECT_NEAR(torque_constant_from_kv_Nm_A(kv), torque_constant_Nm_A(kPolePairs, lambda), 10 * tol<T>());
}

// The seed's Kt = 60/(2 pi KV) is the DC-motor identity: it gives the right torque when multiplied by the
// DC-equivalent current (sqrt(3)/2) iq, not by iq.
TYPED_TEST(MotorConstantsTest, SeedDcKtTimesDcEquivalentCurrentGivesTorque) {
  using T = TypeParam;
  const T kv = T(340), iq = T(5);
  const T tau = torque_constant_from_kv_Nm_A(kv) * iq;
  EXPECT_NEAR(kt_from_kv_dc_equivalent(kv) * (std::sqrt(T(3)) / T(2)) * iq, tau, 10 * tol<T>());
  EXPECT_GT(std::abs(kt_from_kv_dc_equivalent(kv) * iq - tau), T(0.1) * tau);
}

TYPED_TEST(MotorConstantsTest, ReluctanceTorqueAddsForSalientMotor) {
  using T = TypeParam;
  // tau = 1.5 p (lambda iq + (Ld - Lq) id iq): with Ld < Lq, negative id adds torque.
  const T base = electromagnetic_torque_Nm(kPolePairs, T(kLambda), T(1e-4), T(2e-4), T(0), T(3));
  const T with_id = electromagnetic_torque_Nm(kPolePairs, T(kLambda), T(1e-4), T(2e-4), T(-2), T(3));
  EXPECT_NEAR(with_id - base, T(1.5 * kPolePairs * (-1e-4) * (-2.0) * 3.0), 10 * tol<T>());
}

TYPED_TEST(MotorConstantsTest, ElectricalAngleIsPolePairsTimesMechanicalWrapped) {
  using T = TypeParam;
  for (const double th_m : {0.0, 0.1, 1.0, 6.0, 6.3, -0.2, 3 * 2 * test::kPiD + 0.05, -40.0}) {
    double expected = std::fmod(kPolePairs * th_m, 2.0 * test::kPiD);
    if (expected < 0) expected += 2.0 * test::kPiD;
    const T got = electrical_angle_rad(T(th_m), kPolePairs);
    EXPECT_GE(got, T(0));
    EXPECT_LT(got, T(2.0 * test::kPiD));
    // Compare on the circle so 2 pi - eps and 0 count as equal.
    const double diff = std::remainder(static_cast<double>(got) - expected, 2.0 * test::kPiD);
    EXPECT_NEAR(diff, 0.0, sizeof(T) == 4 ? 2e-4 : 1e-9) << th_m;
  }
}

TYPED_TEST(MotorConstantsTest, ElectricalSpeedIsPolePairsTimesMechanical) {
  using T = TypeParam;
  EXPECT_NEAR(electrical_speed_rad_s(T(10), kPolePairs), T(110), tol<T>() * 110);
  EXPECT_NEAR(mechanical_speed_rad_s(T(110), kPolePairs), T(10), tol<T>() * 10);
}

TYPED_TEST(MotorConstantsTest, WrapAngleStaysInRange) {
  using T = TypeParam;
  for (int k = -2000; k <= 2000; ++k) {
    const T x = T(k * 0.0173);
    const T w = wrap_angle_pm_pi_rad(x);
    EXPECT_GE(w, -kPi<T>);
    EXPECT_LT(w, kPi<T>);
    EXPECT_NEAR(std::remainder(static_cast<double>(w) - static_cast<double>(x), 2.0 * test::kPiD), 0.0,
                sizeof(T) == 4 ? 2e-5 : 1e-12);
  }
}

}  // namespace
}  // namespace focrt::foc
