#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "focrt/protocol/protocol.hpp"
#include "test_helpers.hpp"

namespace focrt::protocol {
namespace {

using test::from_hex;
using test::RecordingHandler;
using test::to_hex;

using Server = RegisterServer<RecordingHandler, double>;

TEST(ProtocolServer, AppliesWritesInFrameOrderBetweenBeginAndEnd) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x0001, from_hex("01000a07206000200150ff"));
  ASSERT_TRUE(r.parse.ok());
  ASSERT_EQ(h.writes.size(), 4u);
  EXPECT_EQ(h.writes[0].first, 0x000);
  EXPECT_EQ(h.writes[1].first, 0x020);
  EXPECT_EQ(h.writes[2].first, 0x021);
  EXPECT_EQ(h.writes[3].first, 0x022);
  EXPECT_EQ(h.begin_calls, 1);
  EXPECT_EQ(h.end_calls, 1);
  EXPECT_EQ(r.writes_applied, 4);
}

TEST(ProtocolServer, AppliesNothingOfAFrameWithATrailingDefect) {
  const std::vector<std::string> bad = {
      "01000a07206000200150ff33",    // unknown subframe after valid writes
      "01000a0720600020015",         // values cut short (odd nibble dropped -> 10 bytes)
      "01000a07206000200150ff1480",  // truncated varuint
      "01000a0c7f2000",              // count past the end
      "01000a118080808080",          // overlong varuint
  };
  for (const auto& hex : bad) {
    RecordingHandler h;
    Server s(h, 1);
    const ServeResult r = s.serve(0x8001, from_hex(hex));
    EXPECT_FALSE(r.parse.ok()) << hex;
    EXPECT_EQ(h.calls(), 0) << hex;
    EXPECT_FALSE(r.send_reply) << hex;
  }
  RecordingHandler h;
  Server s(h, 1);
  EXPECT_EQ(s.serve(0x8001, std::vector<std::uint8_t>(65, 0x50)).parse.error, ParseError::kOversize);
  EXPECT_EQ(s.serve(0x8001, std::vector<std::uint8_t>{}).parse.error, ParseError::kEmpty);
  EXPECT_EQ(h.calls(), 0);
}

TEST(ProtocolServer, SendsNoReplyWithoutTheReplyBitButStillApplies) {
  RecordingHandler h;
  h.telemetry = {{reg::kMode, 10.0}};
  Server s(h, 1);
  const ServeResult r = s.serve(0x0001, from_hex("01000a1100"));
  EXPECT_FALSE(r.send_reply);
  EXPECT_EQ(h.writes.size(), 1u);
  EXPECT_TRUE(h.reads.empty());
}

TEST(ProtocolServer, IgnoresFramesForOtherIds) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8002, from_hex("01000a"));
  EXPECT_FALSE(r.addressed);
  EXPECT_EQ(h.calls(), 0);
}

TEST(ProtocolServer, ServesBroadcastFramesAndRepliesFromItsOwnId) {
  RecordingHandler h;
  h.telemetry = {{reg::kMode, 0.0}};
  Server s(h, 5);
  const ServeResult r = s.serve(0x827f, from_hex("1100"));  // from 2 to broadcast, reply requested
  ASSERT_TRUE(r.send_reply);
  EXPECT_EQ(r.reply_id, 0x0502u);
  EXPECT_EQ(to_hex(r.reply.first(3)), "210000");
}

TEST(ProtocolServer, ReplyAndErrorSubframesFromAnotherServerAreNotApplied) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("2101053001023108025050"));
  ASSERT_TRUE(r.parse.ok());
  EXPECT_TRUE(h.writes.empty());
  EXPECT_TRUE(h.reads.empty());
  EXPECT_FALSE(r.send_reply);
}

TEST(ProtocolServer, BeginAndEndBracketEveryValidFrameOnce) {
  RecordingHandler h;
  h.telemetry = {{reg::kMode, 0.0}};
  Server s(h, 1);
  (void)s.serve(0x8001, from_hex("1100"));
  (void)s.serve(0x8001, from_hex("010000"));
  EXPECT_EQ(h.begin_calls, 2);
  EXPECT_EQ(h.end_calls, 2);
}

TEST(ProtocolServer, WriteToReadOnlyRegisterGivesAWriteErrorAndNeverReachesTheHandler) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("010105"));  // write int8 position (read-only)
  EXPECT_TRUE(h.writes.empty());
  ASSERT_TRUE(r.send_reply);
  EXPECT_EQ(to_hex(r.reply.first(3)), "300102");  // register 1, kNotWritable
  EXPECT_EQ(r.write_errors, 1);
}

TEST(ProtocolServer, WriteToUnknownRegisterGivesAWriteError) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("010805"));
  EXPECT_TRUE(h.writes.empty());
  EXPECT_EQ(to_hex(r.reply.first(3)), "300801");
}

TEST(ProtocolServer, HandlerRejectionIsReportedAsAWriteError) {
  RecordingHandler h;
  h.reject_register = reg::kMode;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("0100ff"));
  EXPECT_EQ(to_hex(r.reply.first(3)), "300006");
}

TEST(ProtocolServer, InfiniteOrHugeFloatWriteIsRefusedBeforeTheHandler) {
  RecordingHandler h;
  Server s(h, 1);
  // write float 0x020 = +inf (0x7f800000), then 0x021 = 1e30 (0x7149f2ca)
  const ServeResult r = s.serve(0x8001, from_hex("0e200000807fcaf24971"));
  EXPECT_TRUE(h.writes.empty());
  EXPECT_EQ(to_hex(r.reply.first(6)), "302004302104");
}

TEST(ProtocolServer, FloatScaleAboveOneIsAcceptedButAboveTheWriteBoundIsRefused) {
  RecordingHandler h;
  Server s(h, 1);
  // write float kp scale (0x023) = 1.5 (0x3fc00000), then kd scale (0x024) = 2000 (0x44fa0000)
  const ServeResult r = s.serve(0x8001, from_hex("0d230000c03f0d240000fa44"));
  ASSERT_EQ(h.writes.size(), 1u);
  EXPECT_EQ(h.writes[0].first, reg::kCommandKpScale);
  EXPECT_EQ(h.writes[0].second, 1.5);
  EXPECT_EQ(to_hex(r.reply.first(3)), "302404");
}

TEST(ProtocolServer, NanFloatWritePassesThroughAsNotSet) {
  RecordingHandler h;
  Server s(h, 1);
  (void)s.serve(0x0001, from_hex("0d250000c07f"));  // max torque = NaN
  ASSERT_EQ(h.writes.size(), 1u);
  EXPECT_TRUE(std::isnan(h.writes[0].second));
}

TEST(ProtocolServer, ConsecutiveReadsOfOneTypeShareOneReplySubframe) {
  RecordingHandler h;
  h.telemetry = {{0, 10.0}, {1, 0.5}, {2, -1.0}, {3, 0.25}};
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("1402001402"
                                                 "02"));  // two reads: 0..1 and 2..3
  ASSERT_TRUE(r.send_reply);
  ParsedFrame f;
  ASSERT_TRUE(f.parse(r.reply).ok());
  ASSERT_EQ(f.operations().size(), 1u);
  EXPECT_EQ(f.operations()[0].kind, OpKind::kReply);
  EXPECT_EQ(f.operations()[0].count, 4u);
  EXPECT_EQ(f.value(f.operations()[0], 1).integer, 5000);  // 0.5 rev at 0.0001 rev
}

TEST(ProtocolServer, UnknownRegisterInsideAReadSplitsTheReplyWithAReadError) {
  RecordingHandler h;
  h.telemetry = {{0x007, 50.0}, {0x00a, 30.0}};
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("1c0407"));  // float 0x007..0x00a: 0x008, 0x009 unknown
  ParsedFrame f;
  ASSERT_TRUE(f.parse(r.reply).ok());
  const auto ops = f.operations();
  ASSERT_EQ(ops.size(), 4u);
  EXPECT_EQ(ops[0].kind, OpKind::kReply);
  EXPECT_EQ(ops[0].start, 0x007u);
  EXPECT_EQ(ops[1].kind, OpKind::kReadError);
  EXPECT_EQ(ops[1].start, 0x008u);
  EXPECT_EQ(ops[1].count, register_error::kUnknownRegister);
  EXPECT_EQ(ops[2].start, 0x009u);
  EXPECT_EQ(ops[3].kind, OpKind::kReply);
  EXPECT_EQ(ops[3].start, 0x00au);
  EXPECT_FLOAT_EQ(f.value(ops[3], 0).real, 30.0f);
}

TEST(ProtocolServer, ReadOfAWriteOnlyRegisterGivesAReadError) {
  RecordingHandler h;
  Server s(h, 1);
  const ServeResult r = s.serve(0x8001, from_hex("11b002"));  // 0x130 set output nearest
  EXPECT_TRUE(h.reads.empty());
  EXPECT_EQ(to_hex(r.reply.first(4)), "31b00203");
}

TEST(ProtocolServer, ReplyThatWouldExceedSixtyFourBytesIsCutAndFlagged) {
  RecordingHandler h;
  for (std::uint16_t reg = 0x020; reg <= 0x02d; ++reg) h.telemetry.emplace_back(reg, 1.0);
  for (std::uint16_t reg = 0x040; reg <= 0x048; ++reg) h.telemetry.emplace_back(reg, 1.0);
  Server s(h, 1);
  // float reads 0x020..0x02d (14 regs, 56 bytes + header) and 0x040..0x048 (9 regs)
  const ServeResult r = s.serve(0x8001, from_hex("1c0e201c0940"));
  EXPECT_TRUE(r.reply_overflow);
  EXPECT_LE(r.reply.size(), 64u);
  ParsedFrame f;
  EXPECT_TRUE(f.parse(r.reply).ok());
}

struct EchoStreamHandler : RecordingHandler {
  std::string received;
  std::string outgoing = "OK\r\n";
  void stream_write(std::uint32_t, std::span<const std::uint8_t> bytes) {
    received.append(bytes.begin(), bytes.end());
  }
  std::size_t stream_read(std::uint32_t, std::span<std::uint8_t> out) {
    const std::size_t n = std::min(out.size(), outgoing.size());
    std::copy_n(outgoing.begin(), n, out.begin());
    outgoing.erase(0, n);
    return n;
  }
};

TEST(ProtocolServer, TunnelDataReachesTheHandlerAndItsOutputComesBackAsServerData) {
  EchoStreamHandler h;
  RegisterServer<EchoStreamHandler, double> s(h, 1);
  FrameWriter w;
  const std::string cmd = "conf get servo.pid_dq.kp\n";
  ASSERT_EQ(add_diagnostic_write(w, kDiagnosticChannel, text_bytes(cmd.data(), cmd.size())), cmd.size());
  const ServeResult r = s.serve(0x8001, w.finish());
  EXPECT_EQ(h.received, cmd);
  ParsedFrame f;
  ASSERT_TRUE(f.parse(r.reply).ok());
  const auto bytes = diagnostic_reply_bytes(f, kDiagnosticChannel);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), "OK\r\n");
}

TEST(ProtocolServer, PollReplyRespectsTheRequestedMaximum) {
  EchoStreamHandler h;
  h.outgoing = "0123456789";
  RegisterServer<EchoStreamHandler, double> s(h, 1);
  FrameWriter w;
  ASSERT_TRUE(add_diagnostic_poll(w, kDiagnosticChannel, 4));
  const ServeResult r = s.serve(0x8001, w.finish());
  ParsedFrame f;
  ASSERT_TRUE(f.parse(r.reply).ok());
  const auto bytes = diagnostic_reply_bytes(f, kDiagnosticChannel);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), "0123");
  EXPECT_EQ(h.outgoing, "456789");
}

}  // namespace
}  // namespace focrt::protocol
