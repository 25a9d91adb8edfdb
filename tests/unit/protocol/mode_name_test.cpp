// protocol::mode_name: one name per moteus mode number (register 0x000), "?" for a number that is none.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "focrt/protocol/mode.hpp"

namespace fp = focrt::protocol;

namespace {

TEST(ModeName, EveryModeNumberHasItsOwnName) {
  std::set<std::string> names;
  for (int m = 0; m <= 15; ++m) {
    const char* n = fp::mode_name(static_cast<fp::Mode>(m));
    ASSERT_NE(n, nullptr);
    EXPECT_STRNE(n, "?") << "mode " << m;
    EXPECT_GT(std::strlen(n), 0u) << "mode " << m;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 16u);
}

TEST(ModeName, NamesFollowMoteusDocumentedModes) {
  // moteus docs/protocol/registers.md, "0x000 - Mode": 0 stopped, 1 fault, 9 current, 10 position,
  // 11 timeout, 12 zero velocity, 15 brake.
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(0)), "stopped");
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(1)), "fault");
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(9)), "current");
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(10)), "position");
  EXPECT_NE(std::string(fp::mode_name(static_cast<fp::Mode>(11))).find("timeout"), std::string::npos);
  EXPECT_NE(std::string(fp::mode_name(static_cast<fp::Mode>(12))).find("velocity"), std::string::npos);
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(15)), "brake");
}

TEST(ModeName, ANumberThatIsNoModeIsAQuestionMark) {
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(16)), "?");
  EXPECT_STREQ(fp::mode_name(static_cast<fp::Mode>(255)), "?");
}

}  // namespace
