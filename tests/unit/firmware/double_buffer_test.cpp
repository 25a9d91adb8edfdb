#include "focrt/fw/double_buffer.hpp"

#include <gtest/gtest.h>

namespace focrt::fw {
namespace {

struct Big {
  int a = 0;
  int b = 0;
};

TEST(DoubleBuffer, IsrSeesNothingUntilWrittenThenTheLatestValueOnce) {
  DoubleBuffer<Big> db;
  EXPECT_FALSE(db.isr_swap());
  db.write({1, 1});
  db.write({2, 2});  // overwrites the pending one
  EXPECT_TRUE(db.isr_swap());
  EXPECT_EQ(db.isr_current().a, 2);
  EXPECT_FALSE(db.isr_swap());
  EXPECT_EQ(db.isr_current().b, 2);  // the value stays in use
}

TEST(DoubleBuffer, WritingDoesNotDisturbTheValueInUse) {
  DoubleBuffer<Big> db;
  db.write({1, 1});
  ASSERT_TRUE(db.isr_swap());
  db.write({7, 7});
  EXPECT_EQ(db.isr_current().a, 1);  // until the next period boundary
  ASSERT_TRUE(db.isr_swap());
  EXPECT_EQ(db.isr_current().a, 7);
}

TEST(Published, ReadReturnsTheLastPublishedValue) {
  Published<Big> p;
  p.isr_publish({3, 4});
  EXPECT_EQ(p.read().a, 3);
  Big& v = p.isr_begin();
  v.a = 9;
  v.b = 9;
  p.isr_end();
  EXPECT_EQ(p.read().b, 9);
}

}  // namespace
}  // namespace focrt::fw
