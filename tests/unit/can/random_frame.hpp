// A random CAN frame for the log round-trip tests: standard or extended id, classic or FD (with or without
// bit-rate switch), any valid length and payload.
#pragma once

#include <random>

#include "focrt/can/frame.hpp"

namespace focrt::can::test {

// `with_esi`: also draw the FD error-state indicator (for formats that carry it).
inline Frame random_frame(std::mt19937& rng, bool with_esi) {
  Frame f;
  f.extended = (rng() & 1) != 0;
  f.id = rng() & (f.extended ? kMaxExtendedId : kMaxStandardId);
  f.fd = (rng() & 1) != 0;
  f.brs = f.fd && (rng() & 1) != 0;
  if (with_esi) f.esi = f.fd && (rng() & 1) != 0;
  f.len = f.fd ? dlc_to_length(static_cast<std::uint8_t>(rng() % 16)) : static_cast<std::uint8_t>(rng() % 9);
  for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
  return f;
}

}  // namespace focrt::can::test
