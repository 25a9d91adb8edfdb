#include "focrt/config/firmware_schema.hpp"
#include "focrt/config/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace focrt::config {
namespace {

// Visits the firmware struct field by field, counting, to reach kFirmwareKeys[index] by position.
template <class F>
struct AtIndex {
  std::size_t index;
  F f;
  std::size_t at = 0;
  template <class V>
  void visit(const fw::FieldInfo&, V* v) {
    if (at++ == index) f(v);
  }
};

template <class V>
void store(V* field, double value) {
  if constexpr (std::is_same_v<V, bool>) {
    *field = value != 0.0;
  } else {
    *field = static_cast<V>(value);
  }
}

struct ValueCollector {
  std::array<double, kFirmwareKeyCount> values{};
  std::size_t at = 0;
  template <class V>
  void visit(const fw::FieldInfo&, V* v) {
    values[at++] = static_cast<double>(*v);
  }
};

std::string type_text(FirmwareKeyType t) {
  switch (t) {
    case FirmwareKeyType::kInteger:
      return "integer";
    case FirmwareKeyType::kBool:
      return "bool";
    case FirmwareKeyType::kNumber:
      break;
  }
  return "number";
}

std::string default_text(const FirmwareKey& k) {
  if (k.type == FirmwareKeyType::kBool) return k.default_value != 0.0 ? "true" : "false";
  if (std::isnan(k.default_value)) return "NaN";
  return number_text(k.default_value);
}

std::string range_text(const FirmwareKey& k) {
  if (k.type == FirmwareKeyType::kBool) return "false, true (or 0, 1)";
  const double min = static_cast<double>(k.min), max = static_cast<double>(k.max);
  if (k.min_or_max_only) return number_text(min) + " or " + number_text(max);
  std::string r = std::isinf(max) ? ">= " + number_text(min) : number_text(min) + " .. " + number_text(max);
  if (k.nan_allowed) r += ", or NaN";
  return r;
}

}  // namespace

bool firmware_accepts(const FirmwareKey& k, double value) {
  if (std::isnan(value)) return k.nan_allowed;
  // The firmware parses the value into a float and checks that float (fw::config_set).
  const float f = static_cast<float>(value);
  if (k.type != FirmwareKeyType::kNumber && f != std::floor(f)) return false;
  if (k.min_or_max_only) return f == k.min || f == k.max;
  return f >= k.min && f <= k.max;
}

void FirmwareConfig::set(std::size_t index, double value) {
  if (index >= kFirmwareKeyCount) return;
  auto assign = [value](auto* field) { store(field, value); };
  AtIndex<decltype(assign)> v{index, assign};
  values.serialize(&v);
  if (!sets(index)) set_.push_back(index);
}

bool FirmwareConfig::sets(std::size_t index) const {
  return std::find(set_.begin(), set_.end(), index) != set_.end();
}

std::vector<FirmwareSetting> FirmwareConfig::settings() const {
  ValueCollector c;
  FirmwareSettings copy = values;  // serialize() is not const; the collector only reads
  copy.serialize(&c);
  std::vector<FirmwareSetting> out;
  out.reserve(set_.size());
  for (std::size_t i : set_) out.push_back(FirmwareSetting{&kFirmwareKeys[i], c.values[i]});
  return out;
}

std::string firmware_schema_markdown() {
  std::ostringstream os;
  os << "| key | type | default | range | unit | description |\n|---|---|---|---|---|---|\n";
  for (const FirmwareKey& k : kFirmwareKeys) {
    const std::string_view unit = k.type == FirmwareKeyType::kBool ? "" : k.unit;  // the type says it
    os << "| `" << k.key << "` | " << type_text(k.type) << " | " << default_text(k) << " | " << range_text(k)
       << " | " << unit << " | " << k.doc << " |\n";
  }
  return os.str();
}

}  // namespace focrt::config
