// The configuration's persistent image in a simulated flash: a fixed byte array (erased = 0xff) holding
// one record — magic "FCFG", format version, entry count, then per config field its key's FNV-1a hash and
// its value as float32, then a CRC-32 over everything before it. Keys are stored by hash, not position, so
// an image survives fields being added or reordered: unknown hashes are skipped, missing fields keep the
// defaults. Loading validates every value against the schema (config_set) and refuses the whole image on
// any defect. Not RT, no heap; the bytes are the only state, so a host can save and restore them verbatim.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "focrt/fw/config.hpp"

namespace focrt::fw::can {

inline constexpr std::uint32_t kConfigMagic = 0x47464346;  // "FCFG" little-endian
inline constexpr std::uint16_t kConfigFormatVersion = 1;

template <std::size_t N>
class SimulatedFlash {
 public:
  static constexpr std::size_t kSize = N;
  SimulatedFlash() { erase(); }
  void erase() { bytes_.fill(0xff); }
  [[nodiscard]] std::span<const std::uint8_t> bytes() const { return bytes_; }
  [[nodiscard]] std::span<std::uint8_t> bytes() { return bytes_; }
  // Whole-image program after an erase, as a real sector write does; false if it does not fit.
  [[nodiscard]] bool program(std::span<const std::uint8_t> image) {
    if (image.size() > N) return false;
    erase();
    for (std::size_t i = 0; i < image.size(); ++i) bytes_[i] = image[i];
    ++writes_;
    return true;
  }
  [[nodiscard]] std::uint32_t writes() const { return writes_; }

 private:
  std::array<std::uint8_t, N> bytes_{};
  std::uint32_t writes_ = 0;
};

[[nodiscard]] constexpr std::uint32_t fnv1a(const char* s) {
  std::uint32_t h = 2166136261u;
  for (; *s != '\0'; ++s) {
    h ^= static_cast<std::uint8_t>(*s);
    h *= 16777619u;
  }
  return h;
}

[[nodiscard]] constexpr std::uint32_t crc32(std::span<const std::uint8_t> data) {
  std::uint32_t crc = 0xffffffffu;
  for (const std::uint8_t b : data) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

enum class FlashLoad : std::uint8_t {
  kOk,
  kEmpty,
  kBadMagic,
  kBadVersion,
  kBadLength,
  kBadChecksum,
  kBadValue
};

[[nodiscard]] constexpr const char* to_string(FlashLoad r) {
  switch (r) {
    case FlashLoad::kOk:
      return "ok";
    case FlashLoad::kEmpty:
      return "flash empty";
    case FlashLoad::kBadMagic:
      return "bad magic";
    case FlashLoad::kBadVersion:
      return "unsupported format version";
    case FlashLoad::kBadLength:
      return "bad length";
    case FlashLoad::kBadChecksum:
      return "bad checksum";
    case FlashLoad::kBadValue:
      return "value out of range";
  }
  return "?";
}

namespace detail {
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
inline constexpr std::size_t kHeaderBytes = 8;  // magic, version (u16), count (u16)
inline constexpr std::size_t kEntryBytes = 8;   // key hash, float32 value
}  // namespace detail

// Bytes the image of `cfg` takes.
template <typename T>
[[nodiscard]] std::size_t config_image_size(const ServoConfig<T>& cfg) {
  std::size_t n = 0;
  config_enumerate(cfg, [&](const FieldInfo&, float) { ++n; });
  return detail::kHeaderBytes + n * detail::kEntryBytes + 4;
}

// Not RT. Programs the image of `cfg`; false (flash untouched) if it does not fit.
template <typename T, std::size_t N>
[[nodiscard]] bool save_config(SimulatedFlash<N>& flash, const ServoConfig<T>& cfg) {
  std::array<std::uint8_t, N> image{};
  const std::size_t size = config_image_size(cfg);
  if (size > N) return false;
  std::uint16_t count = 0;
  std::size_t at = detail::kHeaderBytes;
  config_enumerate(cfg, [&](const FieldInfo& f, float v) {
    detail::put_u32(&image[at], fnv1a(f.key));
    detail::put_u32(&image[at + 4], std::bit_cast<std::uint32_t>(v));
    at += detail::kEntryBytes;
    ++count;
  });
  detail::put_u32(&image[0], kConfigMagic);
  image[4] = static_cast<std::uint8_t>(kConfigFormatVersion & 0xffu);
  image[5] = static_cast<std::uint8_t>(kConfigFormatVersion >> 8);
  image[6] = static_cast<std::uint8_t>(count & 0xffu);
  image[7] = static_cast<std::uint8_t>(count >> 8);
  detail::put_u32(&image[at], crc32(std::span<const std::uint8_t>(image.data(), at)));
  return flash.program(std::span<const std::uint8_t>(image.data(), at + 4));
}

// Not RT. Reads the image into `out`, starting from `base` for fields the image lacks; `out` is assigned
// only on kOk. Consistency across fields (derive()) is the caller's check: Servo::configure().
template <typename T>
[[nodiscard]] FlashLoad load_config(std::span<const std::uint8_t> flash, const ServoConfig<T>& base,
                                    ServoConfig<T>& out) {
  if (flash.size() < detail::kHeaderBytes + 4) return FlashLoad::kBadLength;
  const std::uint32_t magic = detail::get_u32(flash.data());
  if (magic == 0xffffffffu) return FlashLoad::kEmpty;
  if (magic != kConfigMagic) return FlashLoad::kBadMagic;
  const auto version = static_cast<std::uint16_t>(flash[4] | (flash[5] << 8));
  if (version != kConfigFormatVersion) return FlashLoad::kBadVersion;
  const std::size_t count = static_cast<std::size_t>(flash[6] | (flash[7] << 8));
  const std::size_t body = detail::kHeaderBytes + count * detail::kEntryBytes;
  if (body + 4 > flash.size()) return FlashLoad::kBadLength;
  if (crc32(flash.first(body)) != detail::get_u32(flash.data() + body)) return FlashLoad::kBadChecksum;
  ServoConfig<T> cfg = base;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t* e = flash.data() + detail::kHeaderBytes + i * detail::kEntryBytes;
    const std::uint32_t hash = detail::get_u32(e);
    const float value = std::bit_cast<float>(detail::get_u32(e + 4));
    const char* key = nullptr;
    config_enumerate(cfg, [&](const FieldInfo& f, float) {
      if (key == nullptr && fnv1a(f.key) == hash) key = f.key;
    });
    if (key == nullptr) continue;  // a field this firmware does not have
    if (config_set(cfg, key, value) != ConfigSetResult::kOk) return FlashLoad::kBadValue;
  }
  out = cfg;
  return FlashLoad::kOk;
}

}  // namespace focrt::fw::can
