#include "focrt/fw/can/config_flash.hpp"

#include <gtest/gtest.h>

#include <set>

using focrt::fw::ServoConfig;
using namespace focrt::fw::can;

TEST(FwCanFlash, ErasedFlashReportsEmpty) {
  SimulatedFlash<1024> flash;
  ServoConfig<float> out;
  EXPECT_EQ(load_config(flash.bytes(), ServoConfig<float>{}, out), FlashLoad::kEmpty);
}

TEST(FwCanFlash, SavedConfigLoadsBackFieldForField) {
  SimulatedFlash<1024> flash;
  ServoConfig<float> cfg;
  cfg.pid_dq_kp_V_A = 0.125f;
  cfg.max_current_A = 12.5f;
  cfg.motor_poles = 14;
  cfg.field_weakening_enable = true;
  ASSERT_TRUE(save_config(flash, cfg));
  ServoConfig<float> out;
  ASSERT_EQ(load_config(flash.bytes(), ServoConfig<float>{}, out), FlashLoad::kOk);
  EXPECT_EQ(out.pid_dq_kp_V_A, 0.125f);
  EXPECT_EQ(out.max_current_A, 12.5f);
  EXPECT_EQ(out.motor_poles, 14);
  EXPECT_TRUE(out.field_weakening_enable);
  EXPECT_TRUE(std::isnan(out.pid_dq_ki_V_A_s));  // NaN ("from the bandwidth") survives too
}

TEST(FwCanFlash, AnyFlippedBitIsRejectedByTheChecksum) {
  SimulatedFlash<1024> flash;
  ASSERT_TRUE(save_config(flash, ServoConfig<float>{}));
  const std::size_t size = config_image_size(ServoConfig<float>{});
  for (std::size_t byte = 8; byte < size; byte += 7) {
    SimulatedFlash<1024> copy = flash;
    copy.bytes()[byte] ^= 0x10;
    ServoConfig<float> out;
    EXPECT_EQ(load_config(copy.bytes(), ServoConfig<float>{}, out), FlashLoad::kBadChecksum) << byte;
  }
}

TEST(FwCanFlash, WrongMagicAndVersionAreRejected) {
  SimulatedFlash<1024> flash;
  ASSERT_TRUE(save_config(flash, ServoConfig<float>{}));
  ServoConfig<float> out;
  SimulatedFlash<1024> magic = flash;
  magic.bytes()[0] ^= 1;
  EXPECT_EQ(load_config(magic.bytes(), ServoConfig<float>{}, out), FlashLoad::kBadMagic);
  SimulatedFlash<1024> version = flash;
  version.bytes()[4] = 2;
  EXPECT_EQ(load_config(version.bytes(), ServoConfig<float>{}, out), FlashLoad::kBadVersion);
}

TEST(FwCanFlash, ImageDoesNotFitASmallFlash) {
  SimulatedFlash<64> flash;
  EXPECT_FALSE(save_config(flash, ServoConfig<float>{}));
  EXPECT_EQ(flash.writes(), 0u);
}

TEST(FwCanFlash, EveryConfigKeyHasADistinctHash) {
  std::set<std::uint32_t> hashes;
  std::size_t n = 0;
  focrt::fw::config_enumerate(ServoConfig<float>{}, [&](const focrt::fw::FieldInfo& f, float) {
    hashes.insert(fnv1a(f.key));
    ++n;
  });
  EXPECT_EQ(hashes.size(), n);
}

TEST(FwCanFlash, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";  // the CRC-32 (IEEE) check value is 0xCBF43926
  EXPECT_EQ(crc32(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s), 9)), 0xcbf43926u);
}
