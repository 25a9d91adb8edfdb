// The fdcanusb line protocol (adapter side) and focrt-fw-sim's line sessions, checked against the fdcanusb
// README ("USB CDC Protocol"), the checksum as moteus' clients compute it (a published known answer and an
// independent nybble-table computation built here from the polynomial), and hand-written expected lines.
#include "focrt/fw/can/host/fdcanusb.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <functional>
#include <sstream>

#include "focrt/fw/can/host/line_session.hpp"
#include "fw_can_test_util.hpp"

using namespace focrt::fw::can::host;
using focrt::can::Frame;

namespace {

// CRC-8 0x97 four bits at a time: a table of the 16 nybble remainders, generated here from the polynomial.
std::uint8_t crc8_by_nybbles(std::string_view s) {
  std::array<std::uint8_t, 16> table{};
  for (unsigned n = 0; n < 16; ++n) {
    unsigned r = n << 4;
    for (int b = 0; b < 4; ++b) r = (r & 0x80u) != 0 ? ((r << 1) ^ 0x97u) & 0xffu : (r << 1) & 0xffu;
    table[n] = static_cast<std::uint8_t>(r);
  }
  unsigned crc = 0;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    crc = table[((crc >> 4) ^ (c >> 4)) & 0xfu] ^ ((crc << 4) & 0xffu);
    crc = table[((crc >> 4) ^ (c & 0xfu)) & 0xfu] ^ ((crc << 4) & 0xffu);
  }
  return static_cast<std::uint8_t>(crc);
}

std::string checksum_of(std::string_view body_with_space) {
  char t[4];
  std::snprintf(t, sizeof t, "%02X", crc8_by_nybbles(body_with_space));
  return std::string(body_with_space) + "*" + t;
}

SendParse send(std::string_view args, std::string_view verb = "send", FrameDefaults d = {}) {
  return parse_can_send(verb, args, d);
}

// A controller stand-in: answers every frame whose id has the reply bit with the request's first byte
// echoed from id 0x100, records what it was given.
struct Echo {
  std::vector<Frame> seen;
  std::optional<Frame> operator()(const Frame& f) {
    seen.push_back(f);
    if ((f.id & 0x8000u) == 0) return std::nullopt;
    Frame r = f;
    r.id = 0x100;
    r.len = 1;
    return r;
  }
};

}  // namespace

TEST(FdcanusbCrc, MatchesThePublishedKnownAnswerAndANybbleTable) {
  // moteus' C++ client tests: crc("can send 0001 20 ") == 0xAE.
  EXPECT_EQ(fdcanusb_crc8("can send 0001 20 "), 0xAE);
  EXPECT_EQ(with_checksum("can send 0001 20"), "can send 0001 20 *AE");
  for (const std::string_view s :
       {"", "OK ", "ERR checksum ", "rcv 0100 2404000A E B F r ", "can send 8001 BF "}) {
    EXPECT_EQ(fdcanusb_crc8(s), crc8_by_nybbles(s)) << s;
  }
  EXPECT_EQ(with_checksum("OK"), checksum_of("OK "));
}

TEST(FdcanusbSend, FlagLettersInAnyCombinationAndSpacing) {
  const auto a = send("8001 0100 BF");
  ASSERT_TRUE(a.frame) << a.fault.detail;
  EXPECT_EQ(a.frame->id, 0x8001u);
  EXPECT_TRUE(a.frame->extended);  // auto-detected: above 11 bits
  EXPECT_TRUE(a.frame->fd);
  EXPECT_TRUE(a.frame->brs);
  for (const char* f :
       {"8001 0100 B F", "8001 0100 FB", "8001 0100  F  B ", "8001 0100 rBF", "8001 0100 E B F"}) {
    const auto p = send(f);
    ASSERT_TRUE(p.frame) << f << ": " << p.fault.detail;
    EXPECT_TRUE(p.frame->fd && p.frame->brs && p.frame->extended) << f;
  }
  const auto b = send("8001 0100 b F");
  ASSERT_TRUE(b.frame);
  EXPECT_FALSE(b.frame->brs);
  EXPECT_TRUE(b.frame->fd);
  const auto c = send("8001 0100 f B");  // classic: no bit-rate switch whatever B says
  ASSERT_TRUE(c.frame);
  EXPECT_FALSE(c.frame->fd);
  EXPECT_FALSE(c.frame->brs);
  EXPECT_EQ(c.frame->len, 2);
  const auto d = send("7ff 01 e");
  ASSERT_TRUE(d.frame);
  EXPECT_FALSE(d.frame->extended);
  const auto e = send("1 01 E");
  ASSERT_TRUE(e.frame);
  EXPECT_TRUE(e.frame->extended);
}

TEST(FdcanusbSend, NoFlagsTakeTheAdapterDefaults) {
  const auto on = send("8001 0100", "send", {true, true});
  ASSERT_TRUE(on.frame);
  EXPECT_TRUE(on.frame->fd && on.frame->brs);
  const auto off = send("8001 0100", "send", {false, false});
  ASSERT_TRUE(off.frame);
  EXPECT_FALSE(off.frame->fd || off.frame->brs);
}

TEST(FdcanusbSend, StdAndExtFixTheIdFormat) {
  const auto s = send("123 01", "std");
  ASSERT_TRUE(s.frame);
  EXPECT_FALSE(s.frame->extended);
  const auto x = send("1 01", "ext");
  ASSERT_TRUE(x.frame);
  EXPECT_TRUE(x.frame->extended);
  const auto bad = send("8001 01", "std");
  ASSERT_FALSE(bad.frame);
  EXPECT_EQ(bad.fault.reply, "bad id");
}

TEST(FdcanusbSend, PaddingToAnFdLengthIsNopAndAcceptedWhenGiven) {
  const auto nine = send("8001 000102030405060708 BF");
  ASSERT_TRUE(nine.frame);
  ASSERT_EQ(nine.frame->len, 12);
  EXPECT_EQ(nine.frame->data[8], 0x08);
  EXPECT_EQ(nine.frame->data[9], 0x50);
  EXPECT_EQ(nine.frame->data[11], 0x50);
  const auto given = send("8001 01000011001F01130D505050 BF");  // the moteus client's own padding
  ASSERT_TRUE(given.frame);
  EXPECT_EQ(given.frame->len, 12);
  EXPECT_EQ(given.frame->data[11], 0x50);
  const auto full = send("8001 " + std::string(128, 'a') + " BF");
  ASSERT_TRUE(full.frame);
  EXPECT_EQ(full.frame->len, 64);
}

TEST(FdcanusbSend, MalformedCommandsGetTheAdaptersReasons) {
  struct Case {
    const char* args;
    const char* verb;
    const char* reply;
    const char* field;
  };
  const std::string too_long = "8001 " + std::string(130, '0');
  const Case cases[] = {
      {"8001 11zz BF", "send", "invalid data", "data"},
      {"8001 110 BF", "send", "data invalid length", "data"},
      {too_long.c_str(), "send", "data invalid length", "data"},
      {"8001 000102030405060708 f", "send", "data invalid length", "data"},
      {"8001 0100 BX", "send", "unknown flag", "flags"},
      {"8001 0100 R", "send", "remote frames not supported", "flags"},
      {"80g1 0100", "send", "bad id", "id"},
      {"123456789 0100", "send", "bad id", "id"},
      {"20000000 0100", "send", "bad id", "id"},
      {"8001 0100 e", "send", "bad id", "id"},
      {"8001", "send", "insufficient options", "data"},
      {"", "send", "insufficient options", "data"},
  };
  for (const auto& c : cases) {
    const auto p = send(c.args, c.verb);
    EXPECT_FALSE(p.frame) << c.args;
    EXPECT_EQ(p.fault.reply, c.reply) << c.args;
    EXPECT_EQ(p.fault.field, c.field) << c.args;
    EXPECT_FALSE(p.fault.detail.empty()) << c.args;
  }
}

TEST(FdcanusbRcv, FormatsAsTheFdcanusbReportsFrames) {
  constexpr std::uint8_t kPayload[] = {0x21, 0x00, 0x0a};
  Frame f = fwcan_test::frame_of(0x100, kPayload);  // FD with bit-rate switch
  f.extended = true;
  EXPECT_EQ(format_rcv_line(f), "rcv 0100 21000A E B F r");
  Frame g;
  g.id = 0x7;
  g.len = 1;
  g.data[0] = 0xff;
  EXPECT_EQ(format_rcv_line(g), "rcv 07 FF e b f r");
  g.id = 0x1fffffff;
  g.extended = true;
  EXPECT_EQ(format_rcv_line(g), "rcv 1FFFFFFF FF E b f r");
}

TEST(FdcanusbAdapter, SendIsAnsweredOkThenTheReply) {
  FdcanusbAdapter a;
  Echo echo;
  std::vector<std::string> out;
  const auto o = a.handle("can send 8001 1100 BF", std::ref(echo), out);
  EXPECT_FALSE(o.refused);
  EXPECT_TRUE(o.sent);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], "OK");
  EXPECT_EQ(out[1], "rcv 0100 11 E B F r");
  ASSERT_EQ(echo.seen.size(), 1u);
  out.clear();
  a.handle("can send 0001 1100 BF", std::ref(echo), out);  // no reply bit: OK only
  EXPECT_EQ(out, std::vector<std::string>{"OK"});
  out.clear();
  const auto bad = a.handle("can send 8001 1100 Q", std::ref(echo), out);
  EXPECT_TRUE(bad.refused);
  EXPECT_EQ(out, std::vector<std::string>{"ERR unknown flag"});
  EXPECT_EQ(echo.seen.size(), 2u);  // a refused frame never reaches the bus
}

TEST(FdcanusbAdapter, AValidChecksumSwitchesChecksumsOnForEveryLine) {
  FdcanusbAdapter a;
  Echo echo;
  std::vector<std::string> out;
  a.handle("can send 8001 1100 BF", std::ref(echo), out);
  EXPECT_EQ(out[0], "OK");  // none yet
  EXPECT_FALSE(a.checksum_active());
  out.clear();
  a.handle(checksum_of("can send 8001 1100 BF "), std::ref(echo), out);
  EXPECT_TRUE(a.checksum_active());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], checksum_of("OK "));
  EXPECT_EQ(out[1], checksum_of("rcv 0100 11 E B F r "));
  out.clear();
  const auto missing = a.handle("can send 8001 1100 BF", std::ref(echo), out);
  EXPECT_TRUE(missing.refused);
  EXPECT_EQ(missing.fault.field, "checksum");
  EXPECT_EQ(out, std::vector<std::string>{checksum_of("ERR checksum ")});
  out.clear();
  a.handle(checksum_of("conf get can.bitrate "), std::ref(echo), out);
  EXPECT_EQ(out, (std::vector<std::string>{checksum_of("1000000 "), checksum_of("OK ")}));
  EXPECT_EQ(echo.seen.size(), 2u);
}

// moteus validates the CRC over the line as received, up to the '*': leading spaces are part of it.
TEST(FdcanusbAdapter, TheChecksumCoversLeadingSpaces) {
  FdcanusbAdapter a;
  Echo echo;
  std::vector<std::string> out;
  a.handle(checksum_of("  can send 8001 1100 BF ") + "\r", std::ref(echo), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], checksum_of("OK "));
  out.clear();
  // The same checksum without the spaces it was computed over is wrong.
  std::string stripped = checksum_of("  can send 8001 1100 BF ");
  stripped.erase(0, 2);
  EXPECT_TRUE(a.handle(stripped, std::ref(echo), out).refused);
  EXPECT_EQ(out, std::vector<std::string>{checksum_of("ERR checksum ")});
}

TEST(FdcanusbAdapter, AWrongChecksumIsRefusedAndSwitchesNothingOn) {
  FdcanusbAdapter a;
  Echo echo;
  std::vector<std::string> out;
  std::string line = checksum_of("can send 8001 1100 BF ");
  line.back() = line.back() == '0' ? '1' : '0';
  const auto o = a.handle(line, std::ref(echo), out);
  EXPECT_TRUE(o.refused);
  EXPECT_EQ(out, std::vector<std::string>{"ERR checksum"});
  EXPECT_FALSE(a.checksum_active());
  EXPECT_TRUE(echo.seen.empty());
  out.clear();
  a.handle("can send 8001 1100 BF", std::ref(echo), out);
  EXPECT_EQ(out[0], "OK");
}

TEST(FdcanusbAdapter, BusStateAndConfiguration) {
  FdcanusbAdapter a;
  Echo echo;
  auto run = [&](std::string_view line) {
    std::vector<std::string> out;
    a.handle(line, std::ref(echo), out);
    return out;
  };
  EXPECT_TRUE(a.bus_on());  // can.autostart
  EXPECT_EQ(run("can on"), std::vector<std::string>{"ERR already in BusOn"});
  EXPECT_EQ(run("can status").back(), "OK");
  const auto config = run("can config");
  ASSERT_EQ(config.size(), 2u);
  // 1 Mbit/s and 5 Mbit/s from 85 MHz at the 0.666 sample point: 85 and 17 quanta, sampled after 57 and 11.
  EXPECT_EQ(config[0], "clk=85000000 np=1 nsjw=28 nts1=56 nts2=28 dp=1 dsjw=6 dts1=10 dts2=6");
  EXPECT_EQ(run("can off"), std::vector<std::string>{"OK"});
  EXPECT_EQ(run("can send 8001 11 BF"), std::vector<std::string>{"ERR not in BusOn state"});
  EXPECT_EQ(run("conf set can.fdcan_frame 0"), std::vector<std::string>{"OK"});
  EXPECT_EQ(run("conf get can.fdcan_frame"), (std::vector<std::string>{"0", "OK"}));
  // mjlib's persistent-config answers, which the fdcanusb firmware gives.
  EXPECT_EQ(run("conf set can.fdcan_frame x"), std::vector<std::string>{"ERR error setting"});
  EXPECT_EQ(run("conf set can.nope 1"), std::vector<std::string>{"ERR error setting"});
  EXPECT_EQ(run("conf get can.nope"), std::vector<std::string>{"ERR error reading"});
  EXPECT_EQ(run("conf get servo.max_current_A"), std::vector<std::string>{"ERR unknown group"});
  EXPECT_EQ(run("can on"), std::vector<std::string>{"OK"});
  run("can send 0001 11");  // no flags: the configured default, now classic
  ASSERT_FALSE(echo.seen.empty());
  EXPECT_FALSE(echo.seen.back().fd);
  EXPECT_EQ(run("conf write"), std::vector<std::string>{"OK"});
  EXPECT_EQ(run("conf default"), std::vector<std::string>{"OK"});
  EXPECT_EQ(run("conf get can.fdcan_frame").front(), "1");
  EXPECT_EQ(run("conf load"), std::vector<std::string>{"OK"});
  EXPECT_EQ(run("conf get can.fdcan_frame").front(), "0");
  const auto all = run("conf enumerate");
  EXPECT_EQ(all.back(), "OK");
  EXPECT_NE(std::find(all.begin(), all.end(), "can.bitrate 1000000"), all.end());
  EXPECT_EQ(run("can fly"), std::vector<std::string>{"ERR unknown subcommand"});
  EXPECT_EQ(run("hello"), std::vector<std::string>{"ERR unknown command"});
}

namespace {
struct FakeServer final : FrameServer {
  Echo echo;
  double t = 0.0;
  std::optional<Frame> on_frame(const Frame& f) override { return echo(f); }
  void advance(double s) override { t += s; }
  [[nodiscard]] double time_s() const override { return t; }
  [[nodiscard]] std::string refusal() const override { return {}; }
};
}  // namespace

TEST(LineSessionScript, BadLinesAreAnsweredCountedAndTheScriptGoesOn) {
  FakeServer server;
  std::istringstream in(
      "can send 8001 11 BF\n"
      "can send 8001 1 BF\n"  // odd
      "(1.000000) can0 00008001##1zz\n"
      "wait soon\n"
      "can send 8001 22 BF\n");
  std::ostringstream out;
  std::ostringstream log;
  const int rc = run_script(server, {0.001, false}, in, out, log);
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(out.str(), "OK\nrcv 0100 11 E B F r\nERR data invalid length\nOK\nrcv 0100 22 E B F r\n");
  EXPECT_NE(log.str().find("line 2: data: odd number of hex digits"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("line 3: data:"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("line 4: seconds:"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("3 of 5 lines refused"), std::string::npos) << log.str();
  EXPECT_EQ(server.echo.seen.size(), 2u);
  EXPECT_DOUBLE_EQ(server.t, 0.002);  // dt after each frame sent
}

TEST(LineSessionScript, CleanScriptExitsZeroAndWaitAdvances) {
  FakeServer server;
  std::istringstream in("# comment\n\nwait 0.25\n00008001##111\n");
  std::ostringstream out;
  std::ostringstream log;
  EXPECT_EQ(run_script(server, {0.001, false}, in, out, log), 0);
  EXPECT_EQ(out.str(), "00000100##111\n");  // the cansend line answered in its own style
  EXPECT_DOUBLE_EQ(server.t, 0.251);
  EXPECT_TRUE(log.str().empty()) << log.str();
}

TEST(LineSessionRealtime, WaitIsRefusedAndAnOverlongLineCounted) {
  FakeServer server;
  std::ostringstream log;
  LineSession s(server, Pace::kRealtime, {}, log);
  std::vector<std::string> out;
  s.handle("wait 1", out);
  EXPECT_EQ(out, std::vector<std::string>{"ERR unknown command"});
  EXPECT_DOUBLE_EQ(server.t, 0.0);
  out.clear();
  s.handle_overlong(out);
  EXPECT_EQ(out, std::vector<std::string>{"ERR line too long"});
  out.clear();
  s.handle("can send 8001 11 BF", out);
  EXPECT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(server.t, 0.0);  // real time: the caller keeps the clock
  EXPECT_EQ(s.refused(), 2u);
}
