// The firmware console read with the flow-controlled diagnostic poll (0x44 -> 0x43), as current moteus
// clients' Stream reads it. The client side is written here from the published byte layout
// (poll [0x44, channel, packet number, max length], answer [0x43, channel, packet number, size, bytes]),
// not with focrt's writer or parser.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "fw_can_test_util.hpp"

using namespace fwcan_test;

namespace {

focrt::can::Frame raw_frame(std::uint32_t id, const std::vector<std::uint8_t>& bytes) {
  return frame_of(id, std::span<const std::uint8_t>(bytes.data(), bytes.size()));
}

// Console text to id 1 in 0x40 frames without the reply bit, so the answer waits in the console.
void write_line(Controller& c, const std::string& line) {
  const std::string text = line + "\n";
  for (std::size_t at = 0; at < text.size(); at += 61) {
    const std::string part = text.substr(at, 61);
    std::vector<std::uint8_t> f = {0x40, 0x01, static_cast<std::uint8_t>(part.size())};
    f.insert(f.end(), part.begin(), part.end());
    while (!focrt::can::is_fd_length(f.size())) f.push_back(0x50);
    EXPECT_FALSE(c.on_frame(raw_frame(0x0001, f)).has_value());
  }
}

struct FlowAnswer {
  std::uint8_t packet = 0;
  std::string data;
};

// One 0x44 poll with the reply bit; the answer decoded by hand (nullopt if it is not one 0x43 + NOPs).
std::optional<FlowAnswer> flow_poll(Controller& c, std::uint8_t ack, std::uint8_t max_length) {
  const auto reply = c.on_frame(raw_frame(0x8001, {0x44, 0x01, ack, max_length}));
  if (!reply || reply->id != 0x100) return std::nullopt;
  const auto p = reply->payload();
  if (p.size() < 4 || p[0] != 0x43 || p[1] != 0x01 || p[3] >= 0x80 || 4u + p[3] > p.size())
    return std::nullopt;
  for (std::size_t i = 4u + p[3]; i < p.size(); ++i) {
    if (p[i] != 0x50) return std::nullopt;
  }
  return FlowAnswer{p[2], std::string(p.begin() + 4, p.begin() + 4 + p[3])};
}

}  // namespace

TEST(FwCanStreamFlow, ConfGetIsReadBackWithFlowControlledPolls) {
  Controller c(x4114_config());
  write_line(c, "conf get servo.max_current_A");
  // The python client's probe: packet 0, max length 1.
  const auto probe = flow_poll(c, 0, 1);
  ASSERT_TRUE(probe.has_value());
  EXPECT_EQ(probe->packet, 1);
  std::string text = probe->data;
  std::uint8_t ack = probe->packet;
  for (int i = 0; i < 10; ++i) {
    const auto a = flow_poll(c, ack, 48);
    ASSERT_TRUE(a.has_value());
    ack = a->packet;
    text += a->data;
  }
  // x4114_class preset: the servo's maximum current is the motor's continuous current.
  EXPECT_EQ(text, "31\r\n");
  EXPECT_EQ(c.sil().servo().config().max_current_A, 31.0f);
  EXPECT_EQ(ack, 2);  // "3" in packet 1, "1\r\n" in packet 2, then empty answers that keep 2
}

TEST(FwCanStreamFlow, ConfEnumerateArrivesWholeThroughLostAnswers) {
  // The same long answer read once with plain 0x42 polls from a second, identical controller.
  Controller reference(x4114_config());
  const std::string expected = console(reference, "conf enumerate", "OK\r\n");
  ASSERT_GT(expected.size(), 1000u);
  ASSERT_EQ(expected.substr(expected.size() - 4), "OK\r\n");

  Controller c(x4114_config());
  write_line(c, "conf enumerate");
  std::mt19937 rng(7);
  std::bernoulli_distribution lost(0.35);
  std::uniform_int_distribution<int> max_length(1, 60);
  std::string text;
  std::uint8_t ack = 0;
  int polls = 0;
  int losses = 0;
  while (text.size() < expected.size() && polls < 20000) {
    ++polls;
    const auto a = flow_poll(c, ack, static_cast<std::uint8_t>(max_length(rng)));
    ASSERT_TRUE(a.has_value());
    if (lost(rng)) {
      ++losses;  // the answer never reached the client: it polls again with its old number
      continue;
    }
    ack = a->packet;
    text += a->data;
  }
  EXPECT_GT(losses, 5) << polls << " polls";
  EXPECT_EQ(text, expected);
  // Nothing more: the console is drained and the number stays.
  const auto after = flow_poll(c, ack, 48);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->packet, ack);
  EXPECT_EQ(after->data, "");
}
