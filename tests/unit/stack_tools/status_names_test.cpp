// The supervisor's state and fault-reason names that focrt status, focrt launch and focrt echo print come
// from interfaces/messages.hpp, one name per number of the IDL's fault_reason and state fields.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "focrt/interfaces/messages.hpp"

namespace fi = focrt::interfaces;

namespace {

TEST(StatusNames, EveryFaultReasonOfTheIdlHasItsOwnName) {
  // focrt_msgs.idl: 0 none, 1 motor fault, 2 motor stale, 3 heartbeat timeout, 4 limit violation,
  // 5 config failed, 6 over-temperature, 7 shutdown.
  const char* const idl_words[] = {"none",  "motor fault", "motor stale", "heartbeat",
                                   "limit", "config",      "temperature", "shutdown"};
  std::set<std::string> names;
  for (int r = 0; r < 8; ++r) {
    const std::string n = fi::fault_reason_name(static_cast<fi::FaultReason>(r));
    EXPECT_NE(n.find(idl_words[r]), std::string::npos) << "reason " << r << ": " << n;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 8u);
  EXPECT_STREQ(fi::fault_reason_name(static_cast<fi::FaultReason>(8)), "?");
}

TEST(StatusNames, EverySupervisorStateHasItsOwnName) {
  std::set<std::string> names;
  for (int s = 0; s < 6; ++s) {
    const std::string n = fi::supervisor_state_name(static_cast<fi::SupervisorState>(s));
    EXPECT_NE(n, "?") << "state " << s;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 6u);
  EXPECT_STREQ(fi::supervisor_state_name(static_cast<fi::SupervisorState>(6)), "?");
}

}  // namespace
