// The deployment's firmware key list is the firmware's own config table: same keys, same ranges, same
// NaN rules, whole numbers where the firmware stores integers or booleans.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>

#include "focrt/config/firmware_keys.hpp"
#include "focrt/fw/config.hpp"

namespace focrt::config {
namespace {

struct Collected {
  double min, max;
  bool nan_allowed;
  bool integer;
};

struct Collector {
  std::map<std::string, Collected> keys;
  template <class V>
  void visit(const fw::FieldInfo& f, V*) {
    keys[f.key] = Collected{static_cast<double>(f.min), static_cast<double>(f.max), f.nan_allowed,
                            !std::is_floating_point_v<V>};
  }
};

bool same(double a, double b) {
  if (std::isinf(a) || std::isinf(b) || a >= kFirmwareInf || b >= kFirmwareInf) {
    return (std::isinf(a) || a >= kFirmwareInf) == (std::isinf(b) || b >= kFirmwareInf);
  }
  return std::fabs(a - b) <= 1e-6 * std::max(1.0, std::fabs(b));
}

TEST(FirmwareKeys, MatchTheFirmwareConfigTable) {
  fw::ServoConfig<float> cfg;
  Collector c;
  cfg.serialize(&c);
  ASSERT_FALSE(c.keys.empty());
  for (const auto& [key, fw] : c.keys) {
    const auto host = find_firmware_key(key);
    ASSERT_TRUE(host.has_value()) << "firmware key " << key << " missing from kFirmwareKeys";
    EXPECT_TRUE(same(host->min, fw.min)) << key << " min " << host->min << " vs " << fw.min;
    EXPECT_TRUE(same(host->max, fw.max)) << key << " max " << host->max << " vs " << fw.max;
    EXPECT_EQ(host->nan_allowed, fw.nan_allowed) << key;
    EXPECT_EQ(host->integer, fw.integer) << key;
  }
  for (const FirmwareKey& k : kFirmwareKeys) {
    EXPECT_TRUE(c.keys.count(std::string(k.key)))
        << "kFirmwareKeys has " << k.key << ", the firmware does not";
  }
}

}  // namespace
}  // namespace focrt::config
