#include "focrt/rt/process_table.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace focrt::rt {
namespace {

TEST(ProcessTable, EveryFifoPriorityIsInRangeAndNoneIs99) {
  for (const ProcessRtSpec& p : kProcessTable) {
    if (p.policy == SchedPolicy::kFifo) {
      EXPECT_GE(p.priority, kMinFifoPriority) << p.name;
      EXPECT_LE(p.priority, kMaxFifoPriority) << p.name;
    } else {
      EXPECT_EQ(p.priority, 0) << p.name;
    }
    EXPECT_NE(p.priority, 99) << p.name;
    EXPECT_FALSE(p.why.empty()) << p.name;
  }
}

TEST(ProcessTable, CommandPathOrderTransportAboveSupervisorAboveController) {
  const auto transport = find_process_rt("focrt-can-transport");
  const auto supervisor = find_process_rt("focrt-supervisor");
  const auto impedance = find_process_rt("focrt-impedance");
  ASSERT_TRUE(transport && supervisor && impedance);
  EXPECT_GT(transport->priority, supervisor->priority);
  EXPECT_GT(supervisor->priority, impedance->priority);
  EXPECT_EQ(transport->cpu, supervisor->cpu);
  EXPECT_EQ(supervisor->cpu, impedance->cpu);
}

TEST(ProcessTable, TelemetryIsNotRealTimeAndNotOnTheCommandPathCpu) {
  const auto telemetry = find_process_rt("focrt-telemetry");
  const auto transport = find_process_rt("focrt-can-transport");
  ASSERT_TRUE(telemetry && transport);
  EXPECT_EQ(telemetry->policy, SchedPolicy::kOther);
  EXPECT_NE(telemetry->cpu, transport->cpu);
}

TEST(ProcessTable, NamesAreUnique) {
  std::set<std::string> names;
  for (const ProcessRtSpec& p : kProcessTable)
    EXPECT_TRUE(names.insert(std::string(p.name)).second) << p.name;
  EXPECT_FALSE(find_process_rt("no-such-process").has_value());
}

}  // namespace
}  // namespace focrt::rt
