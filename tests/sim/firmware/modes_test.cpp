#include <gtest/gtest.h>

#include <cmath>

#include "sim_helpers.hpp"

namespace focrt::fw::test {
namespace {

TEST(SilModes, CurrentModeTracksIq) {
  auto rig = x4114_rig<double>();
  auto sil = make(rig);
  ASSERT_TRUE(sil->configured());
  sil->run(10);
  sil->command(current_cmd(0.0, 5.0));
  sil->run(400);
  auto s = sil->status();
  EXPECT_EQ(s.mode, Mode::kCurrent);
  EXPECT_EQ(s.fault, Fault::kNone);
  EXPECT_NEAR(s.i_q_A, 5.0, 0.2);
  EXPECT_NEAR(sil->plant().motor().state().iq_A, 5.0, 0.2);
}

}  // namespace
}  // namespace focrt::fw::test
