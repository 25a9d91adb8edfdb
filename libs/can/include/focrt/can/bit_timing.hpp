// Bit-level timing of CAN and CAN-FD frames (ISO 11898-1:2015): the exact bit count of a frame from its
// actual bits (dynamic stuff bits, CRC-15 for classic CAN, stuff count + fixed stuff bits + CRC-17/21 for
// CAN-FD), split into the arbitration (nominal rate) and data (data rate, with BRS) phases, and a timeline
// that serialises frames the way a real bus would. Pure computation: no clock, no OS.
#pragma once

#include <cstdint>
#include <limits>

#include "focrt/can/frame.hpp"

namespace focrt::can {

struct BitTiming {
  std::uint32_t nominal_bps = 1'000'000;  // arbitration phase
  std::uint32_t data_bps = 5'000'000;     // FD data phase when BRS is set
};

struct FrameBits {
  std::uint32_t nominal_bits = 0;      // bits sent at the nominal rate, including the 3-bit intermission
  std::uint32_t data_bits = 0;         // bits of the data phase (ESI .. CRC); 0 for classic frames
  std::uint32_t stuff_bits = 0;        // dynamic stuff bits (included in the two counts above)
  std::uint32_t fixed_stuff_bits = 0;  // CAN-FD fixed stuff bits (included above)
  bool data_phase_fast = false;        // BRS: data_bits run at the data rate

  [[nodiscard]] std::uint32_t total() const { return nominal_bits + data_bits; }
};

// Exact bits of this frame on the wire, intermission included.
[[nodiscard]] FrameBits frame_bits(const Frame& frame);
// Upper bound over every payload and identifier of this format: dynamic stuffing at its worst,
// floor((n - 1) / 4) stuff bits over n stuffable bits.
[[nodiscard]] FrameBits worst_case_frame_bits(bool fd, bool brs, bool extended, std::uint8_t len);
[[nodiscard]] std::int64_t duration_ns(const FrameBits& bits, const BitTiming& timing);
[[nodiscard]] inline std::int64_t frame_duration_ns(const Frame& frame, const BitTiming& timing) {
  return duration_ns(frame_bits(frame), timing);
}
// The 3-bit intermission that ends every frame's bus occupancy (receivers already have the frame).
[[nodiscard]] std::int64_t intermission_ns(const BitTiming& timing);
// CRC-15 of classic CAN over the first `bit_count` bits of `bits` (MSB first in each byte).
[[nodiscard]] std::uint16_t crc15(const std::uint8_t* bits, std::uint32_t bit_count);

// Serialises frames in the order they are handed to it: a frame starts when it is ready and the bus is
// idle, and arrives at the receivers when its last bit has been sent.
class BusTimeline {
 public:
  explicit BusTimeline(BitTiming timing = {}) : timing_(timing) {}
  // Earliest time (same clock as ready_ns) the frame could have been received on a real bus: the end of
  // its EOF; the bus is busy until the intermission after it has passed.
  [[nodiscard]] std::int64_t schedule(const Frame& frame, std::int64_t ready_ns);
  [[nodiscard]] std::int64_t busy_ns() const { return busy_ns_; }
  [[nodiscard]] std::int64_t bus_free_ns() const { return bus_free_ns_; }
  // Busy time over [first frame start, last frame end]; 0 before any frame.
  [[nodiscard]] double load() const;

 private:
  BitTiming timing_;
  std::int64_t bus_free_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t first_start_ns_ = 0;
  std::int64_t busy_ns_ = 0;
};

}  // namespace focrt::can
