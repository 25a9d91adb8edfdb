// Instantaneous real and reactive power (Akagi p-q theory) in the alpha-beta and dq frames, scaled so both
// equal the sum of the phase powers v_a i_a + v_b i_b + v_c i_c under focrt's amplitude-invariant Clarke.
// The seed's alpha-beta formulas (p = va ia + vb ib, no factor) are correct only for power-invariant
// scaling; with amplitude-invariant transforms they read 2/3 of the true power. Pure functions; this unit
// must never be given power-invariant quantities.
#pragma once

#include "focrt/foc/constants.hpp"
#include "focrt/foc/transforms.hpp"

namespace focrt::foc {

template <typename T>
struct InstantaneousPower {
  T p_W{};    // real power into the machine
  T q_var{};  // imaginary power, positive for current lagging voltage
};

template <typename T>
[[nodiscard]] inline T phase_power_W(const Abc<T>& v_V, const Abc<T>& i_A) {
  return v_V.a * i_A.a + v_V.b * i_A.b + v_V.c * i_A.c;
}

// p = (3/2)(va ia + vb ib),  q = (3/2)(vb ia - va ib).
template <typename T>
[[nodiscard]] inline InstantaneousPower<T> instantaneous_power(const AlphaBeta<T>& v_V,
                                                               const AlphaBeta<T>& i_A) {
  return {kThreeHalves<T> * (v_V.alpha * i_A.alpha + v_V.beta * i_A.beta),
          kThreeHalves<T> * (v_V.beta * i_A.alpha - v_V.alpha * i_A.beta)};
}

// With zero sequence: the zero-sequence power 3 v0 i0 adds to p (it flows only with a neutral path).
template <typename T>
[[nodiscard]] inline InstantaneousPower<T> instantaneous_power(const AlphaBetaZero<T>& v_V,
                                                               const AlphaBetaZero<T>& i_A) {
  InstantaneousPower<T> s =
      instantaneous_power(AlphaBeta<T>{v_V.alpha, v_V.beta}, AlphaBeta<T>{i_A.alpha, i_A.beta});
  s.p_W += T(3) * v_V.zero * i_A.zero;
  return s;
}

// P = (3/2)(vd id + vq iq),  Q = (3/2)(vq id - vd iq)  (the seed's dq form, already scaled).
template <typename T>
[[nodiscard]] inline InstantaneousPower<T> instantaneous_power(const Dq<T>& v_V, const Dq<T>& i_A) {
  return {kThreeHalves<T> * (v_V.d * i_A.d + v_V.q * i_A.q),
          kThreeHalves<T> * (v_V.q * i_A.d - v_V.d * i_A.q)};
}

// The seed's section-7 formula verbatim (no 3/2): kept to show in tests that it reads 2/3 of the power.
template <typename T>
[[nodiscard]] inline InstantaneousPower<T> instantaneous_power_seed_unscaled(const AlphaBeta<T>& v_V,
                                                                             const AlphaBeta<T>& i_A) {
  return {v_V.alpha * i_A.alpha + v_V.beta * i_A.beta, v_V.beta * i_A.alpha - v_V.alpha * i_A.beta};
}

}  // namespace focrt::foc
