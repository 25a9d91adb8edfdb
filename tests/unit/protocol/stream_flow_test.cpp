// The flow-controlled diagnostic stream (client poll 0x44, server data 0x43) of RegisterServer. The client
// side here is written from the published byte layout (moteus' python Stream and C++ DiagnosticReadFlow /
// DiagnosticFlowResponse), not with focrt's writer or parser:
//   poll  0x44: [0x44, channel (varuint), packet number (one byte), max length (varuint)]
//   reply 0x43: [0x43, channel (varuint), packet number (one byte), size (varuint), size data bytes]
// and the client sends, as the packet number of each poll, the number of the last 0x43 it received.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "focrt/protocol/protocol.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::to_hex;

// Stream handler: bytes in `outgoing` are the server's console output, handed out in order.
struct ConsoleHandler {
  std::string outgoing;
  int reads = 0;
  std::uint32_t write_register(std::uint16_t, double) { return 0; }
  ReadResult<double> read_register(std::uint16_t) { return {0.0, register_error::kUnsupported}; }
  void stream_write(std::uint32_t, std::span<const std::uint8_t>) {}
  std::size_t stream_read(std::uint32_t channel, std::span<std::uint8_t> out) {
    ++reads;
    if (channel != 1) return 0;
    const std::size_t n = std::min(out.size(), outgoing.size());
    std::copy_n(outgoing.begin(), n, out.begin());
    outgoing.erase(0, n);
    return n;
  }
};
using Server = RegisterServer<ConsoleHandler, double>;

constexpr std::uint32_t kToId1WithReply = 0x8001;  // source 0, destination 1, reply requested

std::vector<std::uint8_t> poll_bytes(std::uint8_t channel, std::uint8_t ack, std::uint8_t max_length) {
  return {0x44, channel, ack, max_length};  // channel and max length < 128: one varuint byte each
}

struct FlowReply {
  std::uint8_t channel = 0;
  std::uint8_t packet = 0;
  std::string data;
};

// Decodes a reply frame that must hold exactly one 0x43 subframe followed only by 0x50 padding.
std::optional<FlowReply> decode_reply(std::span<const std::uint8_t> f) {
  if (f.size() < 4 || f[0] != 0x43 || f[1] >= 0x80 || f[3] >= 0x80) return std::nullopt;
  FlowReply r;
  r.channel = f[1];
  r.packet = f[2];
  const std::size_t size = f[3];
  if (4 + size > f.size()) return std::nullopt;
  r.data.assign(f.begin() + 4, f.begin() + 4 + static_cast<std::ptrdiff_t>(size));
  for (std::size_t i = 4 + size; i < f.size(); ++i) {
    if (f[i] != 0x50) return std::nullopt;
  }
  return r;
}

FlowReply poll(Server& s, std::uint8_t ack, std::uint8_t max_length = 48, std::uint8_t channel = 1) {
  const auto bytes = poll_bytes(channel, ack, max_length);
  const ServeResult r = s.serve(kToId1WithReply, bytes);
  EXPECT_TRUE(r.parse.ok());
  EXPECT_TRUE(r.send_reply);
  EXPECT_EQ(r.reply_id, 0x100u);
  const auto d = decode_reply(r.reply);
  EXPECT_TRUE(d.has_value()) << to_hex(r.reply);
  return d.value_or(FlowReply{});
}

TEST(ProtocolStreamFlow, ProbeIsAnsweredWith0x43) {
  ConsoleHandler h;
  h.outgoing = "hello";
  Server s(h, 1);
  // moteus' python Stream probes with packet 0 and max length 1.
  const ServeResult r = s.serve(kToId1WithReply, poll_bytes(1, 0, 1));
  ASSERT_TRUE(r.send_reply);
  EXPECT_EQ(to_hex(r.reply), "4301010168");  // 0x43, channel 1, packet 1, 1 byte, 'h'
  EXPECT_EQ(h.outgoing, "ello");
}

TEST(ProtocolStreamFlow, ProbeOfAnIdleServerGetsPacketZeroWithoutBytes) {
  ConsoleHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(kToId1WithReply, poll_bytes(1, 0, 48));
  ASSERT_TRUE(r.send_reply);
  EXPECT_EQ(to_hex(r.reply), "43010000");
}

TEST(ProtocolStreamFlow, AnAcknowledgementAdvancesToTheNextPacket) {
  ConsoleHandler h;
  h.outgoing = "0123456789";
  Server s(h, 1);
  FlowReply a = poll(s, 0, 4);
  EXPECT_EQ(a.packet, 1);
  EXPECT_EQ(a.data, "0123");
  FlowReply b = poll(s, a.packet, 4);
  EXPECT_EQ(b.packet, 2);
  EXPECT_EQ(b.data, "4567");
  FlowReply c = poll(s, b.packet, 4);
  EXPECT_EQ(c.packet, 3);
  EXPECT_EQ(c.data, "89");
  // Nothing new: the acknowledged number comes back with no bytes, so the client's ack stays 3.
  FlowReply d = poll(s, c.packet, 4);
  EXPECT_EQ(d.packet, 3);
  EXPECT_EQ(d.data, "");
  FlowReply e = poll(s, d.packet, 4);
  EXPECT_EQ(e.packet, 3);
  EXPECT_EQ(e.data, "");
  h.outgoing = "ab";
  FlowReply f = poll(s, e.packet, 4);
  EXPECT_EQ(f.packet, 4);
  EXPECT_EQ(f.data, "ab");
}

TEST(ProtocolStreamFlow, ARepeatedOrOtherNumberRetransmitsTheHeldPacketUnchanged) {
  ConsoleHandler h;
  h.outgoing = "first packet|second";
  Server s(h, 1);
  const ServeResult r1 = s.serve(kToId1WithReply, poll_bytes(1, 0, 13));
  const std::vector<std::uint8_t> sent(r1.reply.begin(), r1.reply.end());
  ASSERT_EQ(decode_reply(sent)->data, "first packet|");
  const std::string left = h.outgoing;
  // The reply was "lost": the client polls with its old number (0) again, then with some other number.
  for (const std::uint8_t ack : {0, 0, 7, 255, 2}) {
    const ServeResult r = s.serve(kToId1WithReply, poll_bytes(1, ack, 13));
    EXPECT_EQ(std::vector<std::uint8_t>(r.reply.begin(), r.reply.end()), sent) << int(ack);
    EXPECT_EQ(h.outgoing, left) << "a retransmission reads no new bytes";
  }
  // Even a poll asking for fewer bytes gets the held packet whole.
  const ServeResult small = s.serve(kToId1WithReply, poll_bytes(1, 0, 1));
  EXPECT_EQ(std::vector<std::uint8_t>(small.reply.begin(), small.reply.end()), sent);
  const FlowReply next = poll(s, 1, 13);
  EXPECT_EQ(next.packet, 2);
  EXPECT_EQ(next.data, "second");
}

TEST(ProtocolStreamFlow, PacketNumbersWrapFrom255ToZero) {
  ConsoleHandler h;
  h.outgoing = std::string(300, 'x');
  Server s(h, 1);
  std::uint8_t ack = 0;
  std::vector<int> numbers;
  for (int i = 0; i < 260; ++i) {
    const FlowReply r = poll(s, ack, 1);
    ASSERT_EQ(r.data, "x");
    numbers.push_back(r.packet);
    ack = r.packet;
  }
  for (int i = 0; i < 260; ++i) EXPECT_EQ(numbers[static_cast<std::size_t>(i)], (i + 1) % 256) << i;
  // After the wrap a poll with the old number 255 is "other" and retransmits packet 4 (the 260th).
  const FlowReply again = poll(s, 255, 1);
  EXPECT_EQ(again.packet, 4);
  EXPECT_EQ(again.data, "x");
  EXPECT_EQ(h.outgoing.size(), 40u);
}

TEST(ProtocolStreamFlow, ALongReplyArrivesWholeThroughRandomLosses) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(32, 126);
  std::string produced;
  for (int i = 0; i < 20000; ++i) produced.push_back(static_cast<char>(byte(rng)));
  ConsoleHandler h;
  Server s(h, 1);
  std::bernoulli_distribution lose_poll(0.1);
  std::bernoulli_distribution lose_reply(0.3);
  std::uniform_int_distribution<int> max_length(1, 100);
  std::uniform_int_distribution<int> chunk(0, 120);
  std::size_t fed = 0;
  std::string received;
  std::uint8_t ack = 0;
  int polls = 0;
  int lost_polls = 0;
  int lost_replies = 0;
  while (received.size() < produced.size() && polls < 200000) {
    // The console produces output at its own pace, also while the client polls.
    const std::size_t add =
        std::min<std::size_t>(static_cast<std::size_t>(chunk(rng)), produced.size() - fed);
    h.outgoing += produced.substr(fed, add);
    fed += add;
    ++polls;
    if (lose_poll(rng)) {
      ++lost_polls;
      continue;  // the server never saw it
    }
    // max length is int8 in moteus' clients; above 60 the frame, not the request, is the limit.
    const ServeResult r =
        s.serve(kToId1WithReply, poll_bytes(1, ack, static_cast<std::uint8_t>(max_length(rng))));
    ASSERT_TRUE(r.send_reply);
    ASSERT_LE(r.reply.size(), 64u);
    if (lose_reply(rng)) {
      ++lost_replies;
      continue;  // the client never saw it
    }
    const auto d = decode_reply(r.reply);
    ASSERT_TRUE(d.has_value());
    ack = d->packet;
    received += d->data;
  }
  EXPECT_GT(lost_polls, 50);
  EXPECT_GT(lost_replies, 150);
  ASSERT_EQ(received.size(), produced.size());
  EXPECT_EQ(received, produced);
  EXPECT_TRUE(h.outgoing.empty());
}

TEST(ProtocolStreamFlow, AReplyCarriesAtMostSixtyBytesOnChannelOne) {
  ConsoleHandler h;
  h.outgoing = std::string(100, 'y');
  Server s(h, 1);
  const ServeResult r = s.serve(kToId1WithReply, poll_bytes(1, 0, 127));
  ASSERT_EQ(r.reply.size(), 64u);
  EXPECT_EQ(decode_reply(r.reply)->data.size(), 60u);  // 64 - (type, channel, packet, size)
}

TEST(ProtocolStreamFlow, APollWithoutTheReplyBitChangesNothing) {
  ConsoleHandler h;
  h.outgoing = "abc";
  Server s(h, 1);
  const ServeResult r = s.serve(0x0001, poll_bytes(1, 0, 48));
  EXPECT_TRUE(r.parse.ok());
  EXPECT_FALSE(r.send_reply);
  EXPECT_EQ(h.reads, 0);
  EXPECT_EQ(poll(s, 0).data, "abc");
}

// moteus clients drain the stream with 0x42 polls before a session (flush_read after "tel stop"): a
// packet the previous client received but never acknowledged must not reach the next client's first 0x44.
TEST(ProtocolStreamFlow, PlainPollsReadNewBytesAndDropTheHeldPacket) {
  ConsoleHandler h;
  h.outgoing = "held|plain";
  Server s(h, 1);
  ASSERT_EQ(poll(s, 0, 5).data, "held|");  // packet 1, never acknowledged by this client
  // 0x42: [0x42, channel, max length] reads the next bytes directly.
  const std::vector<std::uint8_t> plain = {0x42, 0x01, 0x30};
  const ServeResult r = s.serve(kToId1WithReply, plain);
  EXPECT_EQ(to_hex(r.reply).substr(0, 6), "410105");
  EXPECT_NE(to_hex(r.reply).find(to_hex(std::vector<std::uint8_t>{'p', 'l', 'a', 'i', 'n'})),
            std::string::npos);
  // A new client probes with 0: it gets the server's number and no stale bytes, then new output only.
  const FlowReply probe = poll(s, 0, 1);
  EXPECT_EQ(probe.packet, 1);
  EXPECT_EQ(probe.data, "");
  h.outgoing = "OK\r\n";
  const FlowReply next = poll(s, probe.packet, 48);
  EXPECT_EQ(next.packet, 2);
  EXPECT_EQ(next.data, "OK\r\n");
}

TEST(ProtocolStreamFlow, ChannelsKeepTheirOwnPacketsAndUnheldChannelsEchoTheNumber) {
  ConsoleHandler h;
  h.outgoing = "console";
  Server s(h, 1);
  const FlowReply other = poll(s, 0, 48, 2);  // channel 2: its own state, the handler has nothing there
  EXPECT_EQ(other.channel, 2);
  EXPECT_EQ(other.packet, 0);
  EXPECT_EQ(other.data, "");
  const FlowReply far = poll(s, 9, 48, 100);  // beyond the channels with state
  EXPECT_EQ(far.channel, 100);
  EXPECT_EQ(far.packet, 9);
  EXPECT_EQ(far.data, "");
  const FlowReply console = poll(s, 0, 48, 1);
  EXPECT_EQ(console.packet, 1);
  EXPECT_EQ(console.data, "console");
}

TEST(ProtocolStreamFlow, FocrtClientHelpersMatchThePublishedLayout) {
  FrameWriter w;
  ASSERT_TRUE(add_diagnostic_flow_poll(w, kDiagnosticChannel, 0xfe, 48));
  EXPECT_EQ(to_hex(w.data()), "4401fe30");
  ConsoleHandler h;
  h.outgoing = "OK\r\n";
  Server s(h, 1);
  const ServeResult r = s.serve(kToId1WithReply, poll_bytes(1, 0, 48));
  ParsedFrame f;
  ASSERT_TRUE(f.parse(r.reply).ok());
  const auto d = diagnostic_flow_reply(f, kDiagnosticChannel);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->packet, 1);
  EXPECT_EQ(std::string(d->bytes.begin(), d->bytes.end()), "OK\r\n");
  EXPECT_FALSE(diagnostic_flow_reply(f, 2).has_value());
}

}  // namespace
}  // namespace focrt::protocol

namespace focrt::protocol {
namespace {

using test::from_hex;

TEST(ProtocolStreamFlowParser, ReadsChannelPacketNumberAndLength) {
  ParsedFrame f;
  ASSERT_TRUE(f.parse(from_hex("4401ff30")).ok());
  ASSERT_EQ(f.operations().size(), 1u);
  const Operation& poll = f.operations()[0];
  EXPECT_EQ(poll.kind, OpKind::kStreamPollFlow);
  EXPECT_EQ(poll.start, 1u);
  EXPECT_EQ(poll.packet, 0xff);  // one raw byte, not a varuint: 0xff is 255, no continuation
  EXPECT_EQ(poll.count, 48u);
  ASSERT_TRUE(f.parse(from_hex("4301800361626350")).ok());
  const Operation& data = f.operations()[0];
  EXPECT_EQ(data.kind, OpKind::kStreamServerToClientFlow);
  EXPECT_EQ(data.packet, 0x80);
  EXPECT_EQ(std::string(f.stream_bytes(data).begin(), f.stream_bytes(data).end()), "abc");
}

TEST(ProtocolStreamFlowParser, RejectsTruncatedAndSharedFlowSubframes) {
  ParsedFrame f;
  EXPECT_EQ(f.parse(from_hex("4401")).error, ParseError::kTruncatedSubframe);  // no packet number
  EXPECT_EQ(f.parse(from_hex("4401")).offset, 2u);
  EXPECT_EQ(f.parse(from_hex("440100")).error, ParseError::kTruncatedVaruint);  // no max length
  EXPECT_EQ(f.parse(from_hex("43010205616263")).error, ParseError::kTruncatedSubframe);
  EXPECT_EQ(f.parse(from_hex("440100301100")).error, ParseError::kStreamNotAlone);
  EXPECT_EQ(f.parse(from_hex("110044010030")).error, ParseError::kStreamNotAlone);
  EXPECT_TRUE(f.parse(from_hex("4401003050505050")).ok());  // NOP padding is allowed
}

TEST(ProtocolStreamFlowWriter, BuildsAllOrNothingSubframes) {
  FrameWriter w;
  const std::uint8_t abc[] = {'a', 'b', 'c'};
  ASSERT_TRUE(w.add_stream_flow_data(1, 0x81, abc));
  EXPECT_EQ(test::to_hex(w.data()), "43018103616263");
  FrameWriter full;
  EXPECT_EQ(full.stream_flow_room(1), 60u);
  const std::vector<std::uint8_t> sixty_one(61, 0x55);
  EXPECT_FALSE(full.add_stream_flow_data(1, 0, sixty_one));
  EXPECT_TRUE(full.empty());
  EXPECT_TRUE(full.add_stream_flow_data(1, 0, std::span<const std::uint8_t>(sixty_one).first(60)));
  EXPECT_EQ(full.size(), 64u);
  EXPECT_FALSE(full.add_stream_flow_poll(1, 0, 1));
}

}  // namespace
}  // namespace focrt::protocol
