#include "focrt/foc/svpwm.hpp"

#include <algorithm>
#include <limits>

#include "foc_test_util.hpp"

namespace focrt::foc {
namespace {

using test::tol;

FOCRT_FOC_SCALAR_TEST_SUITE(SvpwmTest);

constexpr double kVbus = 24.0;

template <typename T>
AlphaBeta<T> polar(double mag, double angle) {
  return {T(mag * std::cos(angle)), T(mag * std::sin(angle))};
}

template <typename T>
test::StarVoltages star(const Abc<T>& d) {
  return test::star_voltages(d.a, d.b, d.c, kVbus);
}

// Voltage tolerance: duties carry ~1 ulp each, times Vbus.
template <typename T>
constexpr double vtol() {
  return sizeof(T) == 4 ? 5e-5 * kVbus : 1e-12 * kVbus;
}

TYPED_TEST(SvpwmTest, SectorTimesReproduceCommandedVoltageInLinearRegion) {
  using T = TypeParam;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> mag(0.0, kVbus / std::sqrt(3.0)), ang(-test::kPiD, test::kPiD);
  for (int i = 0; i < 5000; ++i) {
    const AlphaBeta<T> v = polar<T>(mag(rng), ang(rng));
    const SvpwmResult<T> r = svpwm_sector_times(v, T(kVbus));
    EXPECT_FALSE(r.saturated);
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(s.alpha, v.alpha, vtol<T>());
    EXPECT_NEAR(s.beta, v.beta, vtol<T>());
  }
}

TYPED_TEST(SvpwmTest, MinMaxReproducesCommandedVoltageInLinearRegion) {
  using T = TypeParam;
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> mag(0.0, kVbus / std::sqrt(3.0)), ang(-test::kPiD, test::kPiD);
  for (int i = 0; i < 5000; ++i) {
    const AlphaBeta<T> v = polar<T>(mag(rng), ang(rng));
    const SvpwmResult<T> r = svpwm_min_max(v, T(kVbus));
    EXPECT_FALSE(r.saturated);
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(s.alpha, v.alpha, vtol<T>());
    EXPECT_NEAR(s.beta, v.beta, vtol<T>());
  }
}

TYPED_TEST(SvpwmTest, SectorTimeMethodEqualsMinMaxMethodEverywhere) {
  using T = TypeParam;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> mag(0.0, kVbus), ang(-test::kPiD, test::kPiD);
  for (const Overmodulation policy : {Overmodulation::kClampCircle, Overmodulation::kClampHexagon}) {
    for (int i = 0; i < 5000; ++i) {
      const AlphaBeta<T> v = polar<T>(mag(rng), ang(rng));
      const SvpwmResult<T> a = svpwm_sector_times(v, T(kVbus), policy);
      const SvpwmResult<T> b = svpwm_min_max(v, T(kVbus), policy);
      EXPECT_NEAR(a.duty.a, b.duty.a, 10 * tol<T>());
      EXPECT_NEAR(a.duty.b, b.duty.b, 10 * tol<T>());
      EXPECT_NEAR(a.duty.c, b.duty.c, 10 * tol<T>());
      EXPECT_NEAR(a.t1, b.t1, 10 * tol<T>());
      EXPECT_NEAR(a.t2, b.t2, 10 * tol<T>());
      EXPECT_NEAR(a.t0, b.t0, 10 * tol<T>());
      EXPECT_EQ(a.sector, b.sector);
      EXPECT_EQ(a.saturated, b.saturated);
    }
  }
}

TYPED_TEST(SvpwmTest, SectorNumberFollowsSixtyDegreeWedgesFromPhaseA) {
  using T = TypeParam;
  for (int k = 1; k <= 6; ++k) {
    for (const double within : {1.0, 30.0, 59.0}) {
      const double deg = (k - 1) * 60.0 + within;
      EXPECT_EQ(svpwm_sector(polar<T>(5.0, deg * test::kPiD / 180.0)), k) << deg;
    }
  }
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{}), 1);
}

// Exactly on a sector edge the vector belongs to the sector it opens: [(k-1)*60, k*60).
TYPED_TEST(SvpwmTest, SectorEdgesBelongToTheSectorTheyOpen) {
  using T = TypeParam;
  const T h = std::sqrt(T(3));  // beta/alpha on the 60-degree lines, formed in T as the code does
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(1), T(0)}), 1);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(1), h}), 2);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(-1), h}), 3);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(-1), T(0)}), 4);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(-1), -h}), 5);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(1), -h}), 6);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(0), T(1)}), 2);
  EXPECT_EQ(svpwm_sector(AlphaBeta<T>{T(0), T(-1)}), 5);
}

// The inscribed circle |v| = Vbus/sqrt(3) touches the hexagon mid-sector: there T0 = 0, one leg is on for
// the whole period and one is off for the whole period.
TYPED_TEST(SvpwmTest, ReachesExactlyVbusOverSqrt3AtHexagonEdge) {
  using T = TypeParam;
  const double vmax = kVbus / std::sqrt(3.0);
  for (int k = 0; k < 6; ++k) {
    const double angle = (30.0 + 60.0 * k) * test::kPiD / 180.0;
    const SvpwmResult<T> r = svpwm_sector_times(polar<T>(vmax * (1.0 - 1e-6), angle), T(kVbus));
    EXPECT_FALSE(r.saturated);
    EXPECT_NEAR(r.t0, T(0), 1e-5);
    EXPECT_NEAR(std::max({r.duty.a, r.duty.b, r.duty.c}), T(1), 1e-5);
    EXPECT_NEAR(std::min({r.duty.a, r.duty.b, r.duty.c}), T(0), 1e-5);
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(std::hypot(s.alpha, s.beta), vmax, 1e-4 * vmax);
    // A little further out is beyond the hexagon there: clamped and flagged.
    EXPECT_TRUE(svpwm_sector_times(polar<T>(vmax * 1.001, angle), T(kVbus)).saturated);
  }
}

// The seed's T1 = sqrt(3) |V|/Vbus sin(60 - theta) Ts is right for amplitude-invariant scaling: at the
// sector edge the hexagon vertex is |V1| = (2/3) Vbus and gives T1 = Ts; the inscribed circle there gives
// only T1 = sqrt(3)/2.
TYPED_TEST(SvpwmTest, SeedTimeFormulaScalingAtSectorEdge) {
  using T = TypeParam;
  const SvpwmResult<T> vertex = svpwm_sector_times(polar<T>(2.0 / 3.0 * kVbus * (1 - 1e-7), 0.0), T(kVbus));
  EXPECT_NEAR(vertex.t1, T(1), 1e-5);
  EXPECT_NEAR(vertex.t2, T(0), 1e-5);
  const SvpwmResult<T> circle = svpwm_sector_times(polar<T>(kVbus / std::sqrt(3.0), 0.0), T(kVbus));
  EXPECT_NEAR(circle.t1 + circle.t2, T(std::sqrt(3.0) / 2.0), 1e-5);
}

TYPED_TEST(SvpwmTest, ZeroVectorsAreSplitEquallyAtBothEnds) {
  using T = TypeParam;
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> mag(0.0, kVbus / std::sqrt(3.0)), ang(-test::kPiD, test::kPiD);
  for (int i = 0; i < 1000; ++i) {
    const SvpwmResult<T> r = svpwm_sector_times(polar<T>(mag(rng), ang(rng)), T(kVbus));
    // Centre-aligned: the leg that is on least is on only during 111 (T0/2); the one on most is off only
    // during 000 (T0/2).
    EXPECT_NEAR(std::min({r.duty.a, r.duty.b, r.duty.c}), r.t0 / T(2), 10 * tol<T>());
    EXPECT_NEAR(std::max({r.duty.a, r.duty.b, r.duty.c}), T(1) - r.t0 / T(2), 10 * tol<T>());
    EXPECT_NEAR(r.t0 + r.t1 + r.t2, T(1), 10 * tol<T>());
  }
}

TYPED_TEST(SvpwmTest, CirclePolicyClampsMagnitudeToLinearLimitPreservingAngle) {
  using T = TypeParam;
  const double vmax = kVbus / std::sqrt(3.0);
  for (int k = 0; k < 36; ++k) {
    const double angle = k * 10.0 * test::kPiD / 180.0 + 0.01;
    const SvpwmResult<T> r =
        svpwm_min_max(polar<T>(2.0 * vmax, angle), T(kVbus), Overmodulation::kClampCircle);
    EXPECT_TRUE(r.saturated);
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(std::hypot(s.alpha, s.beta), vmax, 1e-4 * vmax);
    EXPECT_NEAR(std::remainder(std::atan2(s.beta, s.alpha) - angle, 2 * test::kPiD), 0.0, 1e-4);
  }
}

TYPED_TEST(SvpwmTest, HexagonPolicyProjectsOntoHexagonPreservingAngle) {
  using T = TypeParam;
  for (int k = 0; k < 36; ++k) {
    const double angle = k * 10.0 * test::kPiD / 180.0 + 0.01;
    const SvpwmResult<T> r =
        svpwm_sector_times(polar<T>(kVbus, angle), T(kVbus), Overmodulation::kClampHexagon);
    EXPECT_TRUE(r.saturated);
    // On the hexagon boundary: no zero-vector time left (one leg fully on, one fully off).
    EXPECT_NEAR(r.t0, T(0), 10 * tol<T>());
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(std::remainder(std::atan2(s.beta, s.alpha) - angle, 2 * test::kPiD), 0.0, 1e-4);
    // Boundary distance from the centre along this angle: apothem / cos(angle from mid-sector).
    const double in_sector = std::fmod(angle, test::kPiD / 3.0);
    const double boundary = (kVbus / std::sqrt(3.0)) / std::cos(in_sector - test::kPiD / 6.0);
    EXPECT_NEAR(std::hypot(s.alpha, s.beta), boundary, 1e-4 * boundary);
  }
}

TYPED_TEST(SvpwmTest, HexagonPolicyReproducesVoltageBetweenCircleAndVertex) {
  using T = TypeParam;
  // 0.62 Vbus lies beyond the circle (0.577) but inside the hexagon near a vertex (0.667 at 0 degrees).
  const AlphaBeta<T> v = polar<T>(0.62 * kVbus, 0.05);
  const SvpwmResult<T> r = svpwm_sector_times(v, T(kVbus), Overmodulation::kClampHexagon);
  EXPECT_FALSE(r.saturated);
  const test::StarVoltages s = star(r.duty);
  EXPECT_NEAR(s.alpha, v.alpha, vtol<T>());
  EXPECT_NEAR(s.beta, v.beta, vtol<T>());
  EXPECT_TRUE(svpwm_sector_times(v, T(kVbus), Overmodulation::kClampCircle).saturated);
}

TYPED_TEST(SvpwmTest, DutiesStayInUnitIntervalForAnyCommand) {
  using T = TypeParam;
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> mag(0.0, 1e4), ang(-test::kPiD, test::kPiD);
  for (int i = 0; i < 2000; ++i) {
    const AlphaBeta<T> v = polar<T>(mag(rng), ang(rng));
    for (const SvpwmResult<T>& r : {svpwm_sector_times(v, T(kVbus)), svpwm_min_max(v, T(kVbus))}) {
      for (const T d : {r.duty.a, r.duty.b, r.duty.c}) {
        EXPECT_GE(d, T(0));
        EXPECT_LE(d, T(1));
      }
    }
    const SpwmResult<T> s = spwm(v, T(kVbus));
    for (const T d : {s.duty.a, s.duty.b, s.duty.c}) {
      EXPECT_GE(d, T(0));
      EXPECT_LE(d, T(1));
    }
  }
}

TYPED_TEST(SvpwmTest, InvalidBusGivesHalfDutiesAndFlags) {
  using T = TypeParam;
  for (const T vbus : {T(0), T(-5), std::numeric_limits<T>::quiet_NaN()}) {
    const SvpwmResult<T> r = svpwm_min_max(AlphaBeta<T>{T(1), T(1)}, vbus);
    EXPECT_TRUE(r.saturated);
    EXPECT_EQ(r.duty.a, T(0.5));
    EXPECT_EQ(r.duty.b, T(0.5));
    EXPECT_EQ(r.duty.c, T(0.5));
  }
}

TYPED_TEST(SvpwmTest, SpwmReproducesVoltageUpToHalfVbus) {
  using T = TypeParam;
  for (int k = 0; k < 360; k += 5) {
    const AlphaBeta<T> v = polar<T>(0.5 * kVbus * (1 - 1e-6), k * test::kPiD / 180.0);
    const SpwmResult<T> r = spwm(v, T(kVbus));
    EXPECT_FALSE(r.saturated);
    const test::StarVoltages s = star(r.duty);
    EXPECT_NEAR(s.alpha, v.alpha, vtol<T>());
    EXPECT_NEAR(s.beta, v.beta, vtol<T>());
  }
  const SpwmResult<T> over = spwm(polar<T>(0.6 * kVbus, 0.3), T(kVbus));
  EXPECT_TRUE(over.saturated);
  const test::StarVoltages s = star(over.duty);
  EXPECT_NEAR(std::hypot(s.alpha, s.beta), 0.5 * kVbus, 1e-4 * kVbus);
}

// Largest magnitude a full circle can be reproduced at without saturating, found by bisection over a sweep
// of angles: the ratio SVPWM/SPWM is 2/sqrt(3) (the seed's 15 %).
template <typename T, typename Mod>
double linear_range(Mod modulate) {
  double lo = 0.0, hi = kVbus;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    bool ok = true;
    for (int k = 0; k < 720 && ok; ++k) ok = !modulate(polar<T>(mid, k * test::kPiD / 360.0));
    (ok ? lo : hi) = mid;
  }
  return lo;
}

TYPED_TEST(SvpwmTest, SvpwmToSpwmLinearRangeRatioIsTwoOverSqrt3) {
  using T = TypeParam;
  const double sv = linear_range<T>([](AlphaBeta<T> v) { return svpwm_min_max(v, T(kVbus)).saturated; });
  const double sp = linear_range<T>([](AlphaBeta<T> v) { return spwm(v, T(kVbus)).saturated; });
  EXPECT_NEAR(sv, kVbus / std::sqrt(3.0), 1e-4 * kVbus);
  EXPECT_NEAR(sp, kVbus / 2.0, 1e-4 * kVbus);
  EXPECT_NEAR(sv / sp, 2.0 / std::sqrt(3.0), 1e-4);
}

// 120-degree six-step: one leg floats, the phase-to-phase current direction (from the high leg into the low
// leg) is within 30 degrees of the q axis at every angle.
TYPED_TEST(SvpwmTest, SixStep120KeepsCurrentDirectionWithin30DegreesOfQ) {
  using T = TypeParam;
  int changes = 0, last_step = 0;
  for (int k = 0; k < 3600; ++k) {
    const double theta = k * 2.0 * test::kPiD / 3600.0 + 1e-4;
    const SixStepResult<T> r = six_step(T(theta), T(1), SixStepMode::kConduction120);
    ASSERT_GE(r.floating_phase, 0);
    const double d[3] = {r.duty.a, r.duty.b, r.duty.c};
    int hi = -1, lo = -1;
    for (int x = 0; x < 3; ++x) {
      if (x == r.floating_phase) continue;
      (d[x] > 0.5 ? hi : lo) = x;
    }
    ASSERT_GE(hi, 0);
    ASSERT_GE(lo, 0);
    double i[3] = {0, 0, 0};
    i[hi] = 1;
    i[lo] = -1;
    const double alpha = (2.0 / 3.0) * (i[0] - 0.5 * i[1] - 0.5 * i[2]);
    const double beta = (i[1] - i[2]) / std::sqrt(3.0);
    const double err = std::remainder(std::atan2(beta, alpha) - (theta + test::kPiD / 2.0), 2 * test::kPiD);
    EXPECT_LE(std::abs(err), test::kPiD / 6.0 + 1e-6);
    if (r.step != last_step) ++changes;
    last_step = r.step;
  }
  EXPECT_EQ(changes, 7);  // first assignment plus six commutations per electrical revolution
}

TYPED_TEST(SvpwmTest, SixStep180KeepsVoltageVectorWithin30DegreesOfQ) {
  using T = TypeParam;
  for (int k = 0; k < 3600; ++k) {
    const double theta = k * 2.0 * test::kPiD / 3600.0 + 1e-4;
    const SixStepResult<T> r = six_step(T(theta), T(1), SixStepMode::kConduction180);
    EXPECT_EQ(r.floating_phase, -1);
    const test::StarVoltages s = star(r.duty);
    // A full-amplitude active vector has magnitude (2/3) Vbus.
    EXPECT_NEAR(std::hypot(s.alpha, s.beta), 2.0 / 3.0 * kVbus, 1e-4 * kVbus);
    const double err =
        std::remainder(std::atan2(s.beta, s.alpha) - (theta + test::kPiD / 2.0), 2 * test::kPiD);
    EXPECT_LE(std::abs(err), test::kPiD / 6.0 + 1e-6);
  }
}

// svpwm_duties (the duties-only modulator the firmware's FOC step uses) against svpwm_min_max, which
// derives the same modulation with sector and on-times, and against the phase voltages it must produce.
TYPED_TEST(SvpwmTest, DutiesOnlyModulatorEqualsMinMaxInsideTheHexagon) {
  using T = TypeParam;
  for (int k = 0; k < 3600; ++k) {
    const double th = double(k) * 0.01;
    for (double mag : {0.0, 1.0, 7.0, 13.8, 13.85}) {  // up to the inscribed circle Vbus/sqrt(3) = 13.856
      const AlphaBeta<T> v = polar<T>(mag, th);
      const auto ref = svpwm_min_max(v, T(kVbus));
      const auto d = svpwm_duties(v, T(kVbus));
      ASSERT_FALSE(d.saturated);
      ASSERT_NEAR(double(d.duty.a), double(ref.duty.a), 1e-6);
      ASSERT_NEAR(double(d.duty.b), double(ref.duty.b), 1e-6);
      ASSERT_NEAR(double(d.duty.c), double(ref.duty.c), 1e-6);
    }
  }
}

TYPED_TEST(SvpwmTest, DutiesOnlyModulatorScalesOntoTheHexagonKeepingTheAngleAndDutiesInRange) {
  using T = TypeParam;
  for (int k = 0; k < 360; ++k) {
    const AlphaBeta<T> v = polar<T>(40.0, double(k) * 0.0175);
    const auto d = svpwm_duties(v, T(kVbus));
    const auto ref = svpwm_min_max(v, T(kVbus));  // the library clamps onto the hexagon radially too
    EXPECT_TRUE(d.saturated);
    EXPECT_NEAR(double(d.duty.a), double(ref.duty.a), 1e-5);
    EXPECT_NEAR(double(d.duty.b), double(ref.duty.b), 1e-5);
    EXPECT_NEAR(double(d.duty.c), double(ref.duty.c), 1e-5);
    for (T x : {d.duty.a, d.duty.b, d.duty.c}) {
      EXPECT_GE(x, T(0));
      EXPECT_LE(x, T(1));
    }
  }
}

TYPED_TEST(SvpwmTest, DutiesOnlyModulatorProducesTheCommandedPhaseVoltages) {
  using T = TypeParam;
  // Phase voltage to the star point = duty * Vbus - mean; its Clarke transform must give the command back.
  const auto d = svpwm_duties(AlphaBeta<T>{T(5), T(-3)}, T(kVbus));
  const test::StarVoltages s =
      test::star_voltages(double(d.duty.a), double(d.duty.b), double(d.duty.c), kVbus);
  EXPECT_NEAR(s.alpha, 5.0, 1e-4);
  EXPECT_NEAR(s.beta, -3.0, 1e-4);
}

TYPED_TEST(SvpwmTest, DutiesOnlyModulatorGivesHalfDutiesForAnInvalidBus) {
  using T = TypeParam;
  for (T vbus : {T(0), T(-5), std::numeric_limits<T>::quiet_NaN()}) {
    const auto d = svpwm_duties(AlphaBeta<T>{T(5), T(-3)}, vbus);
    EXPECT_TRUE(d.saturated);
    EXPECT_EQ(d.duty.a, T(0.5));
    EXPECT_EQ(d.duty.b, T(0.5));
    EXPECT_EQ(d.duty.c, T(0.5));
  }
}

}  // namespace
}  // namespace focrt::foc
