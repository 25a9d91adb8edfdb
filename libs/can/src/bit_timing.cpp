#include "focrt/can/bit_timing.hpp"

#include <algorithm>

namespace focrt::can {
namespace {

// Longest frame: extended FD header (38) + 64 bytes of data + CRC: well under this.
constexpr std::uint32_t kMaxBits = 1024;

// The bits of the dynamically stuffed region of one frame, in transmission order, before stuffing.
struct BitStream {
  std::array<std::uint8_t, kMaxBits> bits{};
  std::uint32_t size = 0;
  void push(bool bit) { bits[size++] = bit ? 1 : 0; }
  void push_field(std::uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) push(((value >> i) & 1U) != 0);
  }
};

// Intermission (3) + EOF (7) + ACK delimiter + ACK slot + CRC delimiter: always at the nominal rate.
constexpr std::uint32_t kTrailerBits = 3 + 7 + 1 + 1 + 1;

// Dynamic stuff bits inserted into bits [0, size): after five equal bits a complementary bit follows, and
// that stuff bit starts the next run. Stuff bits inserted before bit index `split` (or after the bit just
// before it) are counted in *before_split; the rest in *after_split.
void count_stuff(const BitStream& s, std::uint32_t split, std::uint32_t* before_split,
                 std::uint32_t* after_split) {
  std::uint8_t run_value = 2;
  int run_len = 0;
  for (std::uint32_t i = 0; i < s.size; ++i) {
    if (s.bits[i] == run_value) {
      ++run_len;
    } else {
      run_value = s.bits[i];
      run_len = 1;
    }
    if (run_len == 5) {
      // The stuff bit follows bit i; it is sent in the phase of bit i + 1.
      if (i + 1 < split) {
        ++*before_split;
      } else {
        ++*after_split;
      }
      run_value = static_cast<std::uint8_t>(1 - run_value);
      run_len = 1;
    }
  }
}

// Arbitration + control fields up to and including the DLC; returns the index of the first bit sent in the
// data phase (ESI) for FD frames.
std::uint32_t push_header(BitStream& s, const Frame& f) {
  s.push(false);  // SOF
  std::uint32_t data_phase_start = 0;
  if (f.extended) {
    s.push_field(f.id >> 18, 11);  // base identifier
    s.push(true);                  // SRR
    s.push(true);                  // IDE
    s.push_field(f.id & 0x3ffff, 18);
  } else {
    s.push_field(f.id, 11);
  }
  if (f.fd) {
    s.push(false);                   // RRS
    if (!f.extended) s.push(false);  // IDE
    s.push(true);                    // FDF
    s.push(false);                   // res
    s.push(f.brs);                   // BRS: the bit rate switches at its sample point
    data_phase_start = s.size;
    s.push(f.esi);
  } else {
    s.push(false);                   // RTR (data frame)
    if (!f.extended) s.push(false);  // IDE
    if (f.extended) s.push(false);   // r1
    s.push(false);                   // r0
  }
  s.push_field(length_to_dlc(f.len), 4);
  for (std::uint8_t i = 0; i < f.len; ++i) s.push_field(f.data[i], 8);
  return data_phase_start;
}

// CAN-FD fixed-stuffed tail: stuff count (4 bits) and CRC-17 (len <= 16) or CRC-21, with a fixed stuff bit
// before the stuff count and after every fourth bit of stuff count + CRC.
void fd_tail_bits(std::uint8_t len, std::uint32_t* bits, std::uint32_t* fixed_stuff) {
  const std::uint32_t crc_bits = len <= 16 ? 17 : 21;
  const std::uint32_t sequence = 4 + crc_bits;
  *fixed_stuff = (sequence + 3) / 4;
  *bits = sequence + *fixed_stuff;
}

}  // namespace

std::uint16_t crc15(const std::uint8_t* bits, std::uint32_t bit_count) {
  std::uint16_t crc = 0;
  for (std::uint32_t i = 0; i < bit_count; ++i) {
    const bool next = ((bits[i] & 1U) != 0) != (((crc >> 14) & 1U) != 0);
    crc = static_cast<std::uint16_t>((crc << 1) & 0x7fff);
    if (next) crc ^= 0x4599;
  }
  return crc;
}

FrameBits frame_bits(const Frame& frame) {
  BitStream s;
  FrameBits out;
  const std::uint32_t data_phase_start = push_header(s, frame);
  if (!frame.fd) {
    const std::uint16_t crc = crc15(s.bits.data(), s.size);
    s.push_field(crc, 15);
    count_stuff(s, s.size, &out.stuff_bits, &out.stuff_bits);
    out.nominal_bits = s.size + out.stuff_bits + kTrailerBits;
    return out;
  }
  std::uint32_t nominal_stuff = 0;
  std::uint32_t data_stuff = 0;
  count_stuff(s, data_phase_start, &nominal_stuff, &data_stuff);
  std::uint32_t tail = 0;
  fd_tail_bits(frame.len, &tail, &out.fixed_stuff_bits);
  out.stuff_bits = nominal_stuff + data_stuff;
  out.nominal_bits = data_phase_start + nominal_stuff + kTrailerBits;
  out.data_bits = (s.size - data_phase_start) + data_stuff + tail;
  out.data_phase_fast = frame.brs;
  return out;
}

FrameBits worst_case_frame_bits(bool fd, bool brs, bool extended, std::uint8_t len) {
  Frame f;
  f.fd = fd;
  f.brs = fd && brs;
  f.extended = extended;
  f.len = len;
  BitStream s;
  const std::uint32_t data_phase_start = push_header(s, f);
  FrameBits out;
  if (!fd) {
    const std::uint32_t stuffable = s.size + 15;
    out.stuff_bits = (stuffable - 1) / 4;
    out.nominal_bits = stuffable + out.stuff_bits + kTrailerBits;
    return out;
  }
  // Stuff bits cost most at the nominal rate: give the arbitration phase its own maximum first.
  const std::uint32_t total_stuff = (s.size - 1) / 4;
  const std::uint32_t nominal_stuff = std::min(total_stuff, (data_phase_start - 1) / 4);
  std::uint32_t tail = 0;
  fd_tail_bits(len, &tail, &out.fixed_stuff_bits);
  out.stuff_bits = total_stuff;
  out.nominal_bits = data_phase_start + nominal_stuff + kTrailerBits;
  out.data_bits = (s.size - data_phase_start) + (total_stuff - nominal_stuff) + tail;
  out.data_phase_fast = f.brs;
  return out;
}

std::int64_t duration_ns(const FrameBits& bits, const BitTiming& timing) {
  const std::uint32_t data_rate = bits.data_phase_fast ? timing.data_bps : timing.nominal_bps;
  // Exact in integers for bit rates that divide 1e9 (1 Mbit/s, 5 Mbit/s, 500 kbit/s, ...); rounded up
  // otherwise.
  const auto ns = [](std::uint64_t n, std::uint32_t bps) {
    return static_cast<std::int64_t>((n * 1'000'000'000ULL + bps - 1) / bps);
  };
  return ns(bits.nominal_bits, timing.nominal_bps) + ns(bits.data_bits, data_rate);
}

std::int64_t intermission_ns(const BitTiming& timing) {
  return static_cast<std::int64_t>((3ULL * 1'000'000'000ULL + timing.nominal_bps - 1) / timing.nominal_bps);
}

std::int64_t BusTimeline::schedule(const Frame& frame, std::int64_t ready_ns) {
  const std::int64_t start = std::max(ready_ns, bus_free_ns_);
  if (busy_ns_ == 0) first_start_ns_ = start;
  const std::int64_t d = frame_duration_ns(frame, timing_);
  bus_free_ns_ = start + d;
  busy_ns_ += d;
  // Receivers take the frame after its end of frame, before the intermission that closes the slot.
  return bus_free_ns_ - intermission_ns(timing_);
}

double BusTimeline::load() const {
  if (busy_ns_ == 0) return 0.0;
  return static_cast<double>(busy_ns_) / static_cast<double>(bus_free_ns_ - first_start_ns_);
}

}  // namespace focrt::can
