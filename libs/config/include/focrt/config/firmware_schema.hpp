// The firmware configuration a deployment sets per motor (`motors[].firmware:`), as the host sees it. There
// is one schema: the firmware's own, fw::ServoConfig::serialize() (firmware/app/include/focrt/fw/config.hpp).
// kFirmwareKeys is that visitor evaluated at compile time — every key in the firmware's order with its type,
// unit, range, NaN rule, default and documentation line — so the host accepts exactly the keys and values
// the firmware accepts. A motor's FirmwareConfig holds the typed settings (FirmwareSettings: the firmware's
// struct in double, its defaults where the deployment sets nothing) that host code reads as fields, and
// which keys the deployment set, in its order: those the supervisor pushes (`conf set KEY VALUE`) and reads
// back. Host-only, not RT.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "focrt/fw/config.hpp"

namespace focrt::config {

// Every firmware setting of one motor, typed, as the firmware stores them (its defaults unless set).
using FirmwareSettings = fw::ServoConfig<double>;

enum class FirmwareKeyType : std::uint8_t {
  kNumber,   // a float field
  kInteger,  // a whole number (counts, modes)
  kBool,     // false/true, written 0/1 on the wire
};

struct FirmwareKey {
  std::string_view key;  // e.g. servo.pid_position.kp
  std::string_view unit;
  std::string_view doc;
  FirmwareKeyType type = FirmwareKeyType::kNumber;
  // The firmware's range, in the float32 it compares a value in (a value is converted to float first).
  float min = 0.0f;
  float max = 0.0f;
  bool nan_allowed = false;      // NaN = "not set" (e.g. gains derived from the bandwidth)
  double default_value = 0.0;    // the field of a default-constructed FirmwareSettings (booleans 0/1)
  bool min_or_max_only = false;  // two choices, min and max (e.g. servo.timeout_mode: 0 or 12)
};

namespace detail {

template <class V>
constexpr FirmwareKeyType firmware_key_type() {
  if constexpr (std::is_same_v<V, bool>) {
    return FirmwareKeyType::kBool;
  } else if constexpr (std::is_integral_v<V>) {
    return FirmwareKeyType::kInteger;
  } else {
    static_assert(std::is_floating_point_v<V>, "a firmware field is a number, an integer or a bool");
    return FirmwareKeyType::kNumber;
  }
}

struct FirmwareKeyCounter {
  std::size_t count = 0;
  template <class V>
  constexpr void visit(const fw::FieldInfo&, V*) {
    ++count;
  }
};

template <std::size_t N>
struct FirmwareKeyCollector {
  std::array<FirmwareKey, N> keys{};
  std::size_t at = 0;
  template <class V>
  constexpr void visit(const fw::FieldInfo& f, V* v) {
    keys[at++] = FirmwareKey{f.key,
                             f.unit,
                             f.doc,
                             firmware_key_type<V>(),
                             f.min,
                             f.max,
                             f.nan_allowed,
                             static_cast<double>(*v),
                             f.min_or_max_only};
  }
};

constexpr std::size_t firmware_key_count() {
  FirmwareSettings s{};
  FirmwareKeyCounter c;
  s.serialize(&c);
  return c.count;
}

}  // namespace detail

inline constexpr std::size_t kFirmwareKeyCount = detail::firmware_key_count();

// The firmware's keys, in its serialize() order.
inline constexpr std::array<FirmwareKey, kFirmwareKeyCount> kFirmwareKeys = [] {
  FirmwareSettings s{};
  detail::FirmwareKeyCollector<kFirmwareKeyCount> c;
  s.serialize(&c);
  return c.keys;
}();

// The key's index in kFirmwareKeys, or kFirmwareKeyCount for a key the firmware does not have.
constexpr std::size_t firmware_key_index(std::string_view key) {
  for (std::size_t i = 0; i < kFirmwareKeys.size(); ++i) {
    if (kFirmwareKeys[i].key == key) return i;
  }
  return kFirmwareKeyCount;
}

constexpr const FirmwareKey* find_firmware_key(std::string_view key) {
  const std::size_t i = firmware_key_index(key);
  return i < kFirmwareKeyCount ? &kFirmwareKeys[i] : nullptr;
}

// True when the firmware accepts `value` for `k` field by field, as its `conf set` checks it: converted to
// float32, NaN only where allowed, a whole number for integers and booleans (0 or 1), inside [min, max]
// (min or max exactly for a key with two choices).
bool firmware_accepts(const FirmwareKey& k, double value);

// One setting the deployment makes: what the supervisor pushes.
struct FirmwareSetting {
  const FirmwareKey* key;
  double value;  // booleans 0/1
};

// A motor's firmware configuration from the deployment.
struct FirmwareConfig {
  FirmwareSettings values{};  // typed: the firmware's defaults with the deployment's keys applied

  // Sets kFirmwareKeys[index] (recorded as set, once, in call order). The loader checks the value first
  // (firmware_accepts); this only stores it, converted to the field's type.
  void set(std::size_t index, double value);
  bool sets(std::size_t index) const;
  bool empty() const { return set_.empty(); }
  std::size_t size() const { return set_.size(); }
  // The keys set, in the order they were set (the deployment's), with their values.
  std::vector<FirmwareSetting> settings() const;

 private:
  std::vector<std::size_t> set_;  // indices into kFirmwareKeys
};

// A Markdown table of every firmware key (key, type, default, range, unit, description), in the
// firmware's order: docs/firmware.md's configuration table.
std::string firmware_schema_markdown();

}  // namespace focrt::config
