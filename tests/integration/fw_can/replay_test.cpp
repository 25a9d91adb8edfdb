// focrt-fw-sim replays committed frame files (replay/, written by make_replay.py) and its output is checked
// against expectations computed here: which lines are answered and when, the reply addressing, and the
// physics of the documented moteus example command (position 0.0096 rev, velocity 0.072 rev/s,
// feed-forward −1.76 N·m, clamped by the firmware to the peak-current torque) on an unloaded rotor: the
// static balance kp·(x_cmd − x) + τ_ff = 0.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "focrt/can/candump.hpp"
#include "focrt/fw/config.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/protocol/protocol.hpp"

namespace protocol = focrt::protocol;

namespace {

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun run_tool(const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(FOCRT_FW_SIM) + " " + args + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  r.status = ::pclose(p);
  return r;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) v.push_back(l);
  }
  return v;
}

const std::string kDir = FOCRT_REPLAY_DIR;

}  // namespace

TEST(FwSimReplay, CandumpSessionAnswersEveryReplyRequestAtItsTimestamp) {
  const auto input = focrt::can::parse_log([] {
    std::ifstream f(kDir + "/session.log");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }());
  ASSERT_FALSE(input.error);
  const ToolRun run = run_tool("--timing log " + kDir + "/session.log");
  ASSERT_EQ(run.status, 0);
  const auto output = focrt::can::parse_log(run.out);
  ASSERT_FALSE(output.error) << output.error->message;

  std::vector<const focrt::can::LogRecord*> requests;
  for (const auto& r : input.records) {
    if (protocol::parse_can_id(r.frame.id).reply_requested) requests.push_back(&r);
  }
  ASSERT_EQ(output.records.size(), requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const auto& rep = output.records[i];
    EXPECT_EQ(rep.time_us, requests[i]->time_us) << i;  // served in the main loop at the frame's instant
    EXPECT_EQ(rep.interface, "can0");
    EXPECT_EQ(rep.frame.id, 0x100u) << i;  // from servo 1 to host 0
    EXPECT_TRUE(rep.frame.fd);
  }
}

TEST(FwSimReplay, DocumentedCommandSettlesWhereFeedForwardBalancesTheSpring) {
  const ToolRun run = run_tool("--timing log " + kDir + "/session.log");
  ASSERT_EQ(run.status, 0);
  const auto output = focrt::can::parse_log(run.out);
  ASSERT_FALSE(output.error);
  ASSERT_GE(output.records.size(), 10u);
  const double kp = focrt::fw::ServoConfig<double>{}.pid_position_kp_Nm_rev;
  const double x_cmd = 96 * 0.0001;    // int16 position LSB
  const double v_cmd = 288 * 0.00025;  // int16 velocity LSB
  const double tau_ff = -176 * 0.01;   // int16 torque LSB
  // The firmware clamps the feed-forward to what the peak current can make: Kt_q = (3/2)·p·λ for the
  // tool's default motor (x4114 class), 50 A peak. −1.76 N·m is beyond that.
  const auto motor = focrt::motor::x4114_class<double>();
  const double tau_max = motor.peak_current_A * 1.5 * motor.pole_pairs * motor.flux_linkage_Wb;
  ASSERT_LT(tau_max, -tau_ff);
  const double x_expected = x_cmd - tau_max / kp;  // kp·(x_cmd − x) + τ_ff,clamped = 0
  const double sawtooth = v_cmd * 0.010;           // the setpoint advances between 10 ms commands

  const auto t0 = output.records.front().time_us;
  std::vector<protocol::ServoState<double>> states;
  for (const auto& r : output.records) {
    protocol::ServoState<double> s;
    ASSERT_TRUE(protocol::parse_servo_reply(r.frame.payload(), s).ok());
    states.push_back(s);
    if (r.time_us - t0 > 300000 && r.time_us - t0 < 520000) {  // settled, still commanded
      EXPECT_EQ(*s.mode, 10);
      EXPECT_NEAR(s.position_rev, x_expected + sawtooth / 2, sawtooth / 2 + 0.004) << r.time_us - t0;
      EXPECT_NEAR(s.torque_Nm, 0.0, 0.05);  // no load: the spring and the feed-forward cancel
      EXPECT_NEAR(s.voltage_V, 24.0, 0.5);
      EXPECT_EQ(*s.fault, 0);
    }
  }
  // First line: before any command the servo is stopped. The stop's own reply still shows mode 10 (the
  // stop reaches the ISR at the next period); the query 10 ms later shows mode 0.
  EXPECT_EQ(*states.front().mode, 0);
  EXPECT_EQ(*states[states.size() - 2].mode, 10);
  EXPECT_EQ(*states.back().mode, 0);
}

TEST(FwSimReplay, FdcanusbConsoleScriptAnswersConfGet) {
  const ToolRun run = run_tool(kDir + "/console.fdcanusb");
  ASSERT_EQ(run.status, 0);
  const auto lines = lines_of(run.out);
  // fdcanusb answers every `can send` with OK; replies are `rcv ID HEX FLAGS` (README "USB CDC Protocol").
  ASSERT_EQ(lines.size(), 6u) << run.out;
  EXPECT_EQ(lines[0], "OK");
  std::string text;
  for (const auto& l : lines) {
    if (l.rfind("rcv ", 0) != 0) continue;
    std::istringstream fields(l.substr(4));
    std::string id;
    std::string hex;
    fields >> id >> hex;
    EXPECT_EQ(std::stoul(id, nullptr, 16), 0x100u) << l;
    std::vector<std::string> flags;
    for (std::string f; fields >> f;) flags.push_back(f);
    // Standard id (0x100 fits 11 bits, as moteus answers), BRS and FD as the request, a data frame.
    EXPECT_EQ(flags, (std::vector<std::string>{"e", "B", "F", "r"})) << l;
    std::vector<std::uint8_t> bytes;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
      bytes.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    protocol::ParsedFrame p;
    ASSERT_TRUE(p.parse(bytes).ok()) << l;
    if (const auto b = protocol::diagnostic_reply_bytes(p, protocol::kDiagnosticChannel)) {
      text.append(reinterpret_cast<const char*>(b->data()), b->size());
    }
  }
  const double kp = focrt::fw::ServoConfig<double>{}.pid_position_kp_Nm_rev;
  EXPECT_EQ(text, std::to_string(static_cast<int>(kp)) + "\r\n");
}

// A script goes on past a malformed line (answered ERR as the fdcanusb answers it, named on stderr with its
// line and field) and exits 1 at the end.
TEST(FwSimReplay, MalformedInputNamesTheLineAndFieldAndTheScriptGoesOn) {
  const std::string path = ::testing::TempDir() + "/fwsim_bad.txt";
  {
    std::ofstream f(path);
    f << "can send 8001 140400130d\n# fine so far\ncan send 8001 14040\ncan send 8001 140400130d\n";
  }
  const std::string cmd = std::string(FOCRT_FW_SIM) + " " + path + " 2>&1 >/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  const int status = ::pclose(p);
  EXPECT_NE(status, 0);
  EXPECT_NE(std::string(buf, n).find("line 3: data:"), std::string::npos) << std::string(buf, n);
  const ToolRun run = run_tool(path);
  EXPECT_NE(run.status, 0);
  const auto lines = lines_of(run.out);
  ASSERT_EQ(lines.size(), 5u) << run.out;  // OK rcv, ERR, OK rcv
  EXPECT_EQ(lines[2], "ERR data invalid length");
  EXPECT_EQ(lines[3], "OK");
  EXPECT_EQ(lines[4].rfind("rcv 0100 24", 0), 0u) << lines[4];
}

namespace {
std::string tunnel_line(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (const unsigned char ch : text + "\n") {
    hex += kHex[ch >> 4];
    hex += kHex[ch & 0xf];
  }
  char len[8];
  std::snprintf(len, sizeof len, "%02zx", text.size() + 1);
  return "can send 8001 4001" + std::string(len) + hex + "\n";
}
}  // namespace

TEST(FwSimReplay, FlashFileKeepsConfWriteAcrossRuns) {
  const std::string flash = ::testing::TempDir() + "/fwsim_flash_" + std::to_string(::getpid()) + ".bin";
  std::remove(flash.c_str());
  const std::string first = ::testing::TempDir() + "/fwsim_first.txt";
  const std::string second = ::testing::TempDir() + "/fwsim_second.txt";
  std::ofstream(first) << tunnel_line("conf set servo.pid_position.kp 4.5") << tunnel_line("conf write");
  std::ofstream(second) << tunnel_line("conf get servo.pid_position.kp");
  ASSERT_EQ(run_tool("--flash " + flash + " " + first).status, 0);
  const ToolRun r = run_tool("--flash " + flash + " " + second);
  ASSERT_EQ(r.status, 0);
  // rcv 0100 41 01 LEN "4.5\r\n" (the fdcanusb writes upper-case hex, the id in whole bytes)
  EXPECT_NE(r.out.find("rcv 0100 410105342E350D0A"), std::string::npos) << r.out;
  std::remove(flash.c_str());
}
