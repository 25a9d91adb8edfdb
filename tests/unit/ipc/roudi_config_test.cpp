// config/roudi.toml provides a mempool for every message type, and topic names carry the robot name.
// No RouDi needed.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"

namespace focrt::ipc {
namespace {

struct Pool {
  std::uint32_t size;
  std::uint32_t count;
};

// Minimal reader for the [[segment.mempool]] size/count pairs of RouDi's TOML.
std::vector<Pool> read_pools(const std::string& path) {
  std::ifstream in(path);
  std::vector<Pool> pools;
  std::string line;
  const std::regex kv(R"(^\s*(size|count)\s*=\s*(\d+)\s*$)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.find("[[segment.mempool]]") != std::string::npos) pools.push_back({0, 0});
    if (std::regex_match(line, m, kv) && !pools.empty()) {
      (m[1] == "size" ? pools.back().size : pools.back().count) =
          static_cast<std::uint32_t>(std::stoul(m[2]));
    }
  }
  return pools;
}

// The pool RouDi would pick (the smallest that fits) must exist and hold at least `min_count` chunks.
void expect_fits(const std::vector<Pool>& pools, std::uint32_t chunk, std::uint32_t min_count,
                 const char* what) {
  const Pool* best = nullptr;
  for (const Pool& p : pools) {
    if (p.size >= chunk && (best == nullptr || p.size < best->size)) best = &p;
  }
  ASSERT_NE(best, nullptr) << what << " needs a " << chunk << "-byte chunk";
  EXPECT_GE(best->count, min_count) << what;
  EXPECT_EQ(best->size % 8, 0u) << what;
}

TEST(RoudiConfig, EveryMessageTypeHasAMempoolWithRoomForTelemetryQueues) {
  const auto pools = read_pools(std::string(FOCRT_CONFIG_DIR) + "/roudi.toml");
  ASSERT_FALSE(pools.empty());
  // Chunk = header + payload, computed by iceoryx itself; at least 2 publishers' worth of 2 x 256-deep
  // queues.
  EXPECT_GT(required_chunk_size<interfaces::MotorStates>(), sizeof(interfaces::MotorStates));
  expect_fits(pools, required_chunk_size<interfaces::MotorStates>(), 520, "MotorStates");
  expect_fits(pools, required_chunk_size<interfaces::MotorCommands>(), 520, "MotorCommands");
  expect_fits(pools, required_chunk_size<interfaces::JointCommands>(), 520, "JointCommands");
  expect_fits(pools, required_chunk_size<interfaces::ControllerHeartbeat>(), 520, "ControllerHeartbeat");
  expect_fits(pools, required_chunk_size<interfaces::SupervisorStatus>(), 260, "SupervisorStatus");
  // Two setpoint topics (raw and vetted), each one publisher + queue-1 readers + a tool's queue.
  expect_fits(pools, required_chunk_size<interfaces::JointSetpoints>(), 64, "JointSetpoints");
  expect_fits(pools, required_chunk_size<interfaces::LoopStats>(), 5 * 20, "LoopStats (5 processes)");
}

TEST(Topics, ServiceDescriptionCarriesTheRobotNameAndTopic) {
  const auto s = service_for<interfaces::MotorStates>("leg");
  EXPECT_EQ(std::string(s.getServiceIDString().c_str()), "focrt");
  EXPECT_EQ(std::string(s.getInstanceIDString().c_str()), "leg");
  EXPECT_EQ(std::string(s.getEventIDString().c_str()), "MotorStates");
  const auto l = service_for<interfaces::LoopStats>("leg", "focrt-impedance");
  EXPECT_EQ(std::string(l.getEventIDString().c_str()), "LoopStats.focrt-impedance");
  EXPECT_FALSE(service_for<interfaces::MotorStates>("leg") == service_for<interfaces::MotorStates>("quad"));
}

}  // namespace
}  // namespace focrt::ipc
