// Mathematical constants for the FOC core, as template variables so float code never touches a double.
// This unit only holds exact constants (rounded once to T); it must never hold tuning values or defaults.
#pragma once

#include <numbers>

namespace focrt::foc {

template <typename T>
inline constexpr T kPi = std::numbers::pi_v<T>;
template <typename T>
inline constexpr T kTwoPi = T(2) * std::numbers::pi_v<T>;
template <typename T>
inline constexpr T kHalfPi = std::numbers::pi_v<T> / T(2);
template <typename T>
inline constexpr T kPiOver3 = std::numbers::pi_v<T> / T(3);
template <typename T>
inline constexpr T kTwoPiOver3 = T(2) * std::numbers::pi_v<T> / T(3);
template <typename T>
inline constexpr T kSqrt3 = std::numbers::sqrt3_v<T>;
template <typename T>
inline constexpr T kInvSqrt3 = std::numbers::inv_sqrt3_v<T>;
template <typename T>
inline constexpr T kSqrt3Over2 = std::numbers::sqrt3_v<T> / T(2);
template <typename T>
inline constexpr T kTwoOverSqrt3 = T(2) * std::numbers::inv_sqrt3_v<T>;
template <typename T>
inline constexpr T kTwoThirds = T(2) / T(3);
template <typename T>
inline constexpr T kOneThird = T(1) / T(3);
template <typename T>
inline constexpr T kThreeHalves = T(3) / T(2);
// rad/s per RPM.
template <typename T>
inline constexpr T kRpmToRadS = T(2) * std::numbers::pi_v<T> / T(60);

}  // namespace focrt::foc
