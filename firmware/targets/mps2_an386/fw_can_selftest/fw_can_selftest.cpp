// The CAN register server on the Cortex-M4F, float32: libs/protocol's parser and server and firmware/can's
// register map and console, on the real servo closed-loop with the float32 plant. The frames are the
// documented moteus examples (docs/protocol/can.md), so the expected bytes come from moteus, not from
// focrt. Exit status = number of failed checks.
#include <cstdint>
#include <cstring>
#include <span>

#include "focrt/fw/can/can_node.hpp"
#include "focrt/fw/sil/sil_controller.hpp"
#include "focrt/m4/semihosting.hpp"
#include "focrt/motor/presets.hpp"
#include "focrt/protocol/diagnostic.hpp"
#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"

namespace {

using namespace focrt;
using m4::sh_write;

int g_failures = 0;

void check(bool ok, const char* what) {
  sh_write(ok ? "  ok   " : "  FAIL ");
  sh_write(what);
  sh_write("\n");
  if (!ok) ++g_failures;
}

template <std::size_t N>
std::span<const std::uint8_t> bytes(const std::uint8_t (&b)[N]) {
  return {b, N};
}

}  // namespace

int main() {
  sh_write("fw_can_selftest: register server + console on Cortex-M4F (float32)\n");
  const motor::PlantConfig<float> plant = fw::sil::plant_config_for(motor::x4114_class<float>());
  const fw::ServoConfig<float> cfg = fw::sil::servo_config_for(plant);
  static fw::sil::SilController<float> sil(plant, cfg);
  static fw::can::CanNode<fw::sil::SilController<float>::ServoType, float>::Flash flash;
  static fw::can::CanNode<fw::sil::SilController<float>::ServoType, float> node(sil.servo(), 1, flash, cfg);
  check(node.configured(), "node configured from defaults (blank flash)");
  auto run_ms = [&](int ms) {
    for (int i = 0; i < ms * 40; ++i) sil.step();
  };
  run_ms(5);

  // moteus can.md: "can send 8001 01000a07206000200150ff140400130d" — mode 10, position/velocity/ff
  // torque as three int16, then reads of 4 int16 from register 0 and 3 int8 from register 0x0d.
  const std::uint8_t command[] = {0x01, 0x00, 0x0a, 0x07, 0x20, 0x60, 0x00, 0x20,
                                  0x01, 0x50, 0xff, 0x14, 0x04, 0x00, 0x13, 0x0d};
  auto r = node.poll(0x8001, bytes(command));
  check(r.addressed && r.send_reply, "example command addressed to id 1 asks for a reply");
  check(r.reply_id == 0x0100, "reply id is (servo 1 << 8) | host 0 = 0x0100");
  check(r.writes_applied == 4 && r.write_errors == 0, "four register writes applied");
  check(r.reads_answered == 7 && r.read_errors == 0, "seven register reads answered");
  run_ms(20);

  // Query only: the reply must start as moteus' documented reply does, 24 04 00 then mode 10 (0a 00).
  const std::uint8_t query[] = {0x14, 0x04, 0x00};
  r = node.poll(0x8001, bytes(query));
  const std::uint8_t expected_prefix[] = {0x24, 0x04, 0x00, 0x0a, 0x00};
  check(r.send_reply && r.reply.size() >= 5 && std::memcmp(r.reply.data(), expected_prefix, 5) == 0,
        "query reply starts 24 04 00 0a 00 (reply int16 x4 from 0, mode = 10 position)");

  // A truncated stop (write int8 count 1 to register 0 with its value missing) must change nothing.
  const std::uint8_t truncated_stop[] = {0x01, 0x00};
  r = node.poll(0x8001, bytes(truncated_stop));
  check(r.writes_applied == 0, "truncated frame applies no write");
  run_ms(2);
  check(sil.servo().status().mode == fw::Mode::kPosition, "servo still in position mode after it");
  const std::uint8_t stop[] = {0x01, 0x00, 0x00};
  r = node.poll(0x0001, bytes(stop));
  check(r.writes_applied == 1 && !r.send_reply, "stop applied, no reply without the reply bit");
  run_ms(2);
  check(sil.servo().status().mode == fw::Mode::kStopped, "servo stopped");

  // Diagnostic tunnel: "conf get servo.pwm_rate_hz" must answer 40000, the configured PWM rate.
  const char text[] = "conf get servo.pwm_rate_hz\n";
  protocol::FrameWriter w;
  const std::size_t packed = protocol::add_diagnostic_write(w, protocol::kDiagnosticChannel,
                                                            protocol::text_bytes(text, sizeof(text) - 1));
  check(packed == sizeof(text) - 1, "console command fits one tunnel frame");
  // The write itself asks for a reply, so the answer may come back with it or with the following poll.
  r = node.poll(0x8001, w.data());
  protocol::ParsedFrame reply;
  auto answer = reply.parse(r.reply).ok()
                    ? protocol::diagnostic_reply_bytes(reply, protocol::kDiagnosticChannel)
                    : std::nullopt;
  if (!answer || answer->empty()) {
    w.clear();
    check(protocol::add_diagnostic_poll(w, protocol::kDiagnosticChannel, 48), "tunnel poll built");
    r = node.poll(0x8001, w.data());
    answer = reply.parse(r.reply).ok() ? protocol::diagnostic_reply_bytes(reply, protocol::kDiagnosticChannel)
                                       : std::nullopt;
  }
  const char expected_answer[] = "40000";
  const bool right = answer && answer->size() >= 5 && std::memcmp(answer->data(), expected_answer, 5) == 0;
  check(right, "conf get servo.pwm_rate_hz answers 40000 over the tunnel");
  if (answer) {
    char shown[64] = {};
    for (std::size_t i = 0; i < answer->size() && i + 1 < sizeof(shown); ++i) {
      shown[i] = static_cast<char>((*answer)[i]);
    }
    sh_write("  servo.pwm_rate_hz = ");
    sh_write(shown);
  }

  // Flow-controlled read (0x44 poll -> 0x43 answer), bytes as moteus clients send them: the command goes in
  // without the reply bit, then [0x44, channel 1, packet 0, max 48] must answer packet 1 with "40000\r\n",
  // the same poll again must resend packet 1 unchanged, and acknowledging 1 gives packet 1 with no bytes.
  protocol::FrameWriter again;
  (void)protocol::add_diagnostic_write(again, protocol::kDiagnosticChannel,
                                       protocol::text_bytes(text, sizeof(text) - 1));
  r = node.poll(0x0001, again.data());
  check(!r.send_reply, "console command without the reply bit");
  const std::uint8_t flow_poll[] = {0x44, 0x01, 0x00, 0x30};
  const std::uint8_t expected_flow[] = {0x43, 0x01, 0x01, 0x07, '4', '0', '0', '0', '0', '\r', '\n'};
  r = node.poll(0x8001, bytes(flow_poll));
  std::uint8_t first[64] = {};
  const std::size_t first_size = r.reply.size();
  for (std::size_t i = 0; i < first_size && i < sizeof(first); ++i) first[i] = r.reply[i];
  check(r.send_reply && first_size >= sizeof(expected_flow) &&
            std::memcmp(first, expected_flow, sizeof(expected_flow)) == 0,
        "0x44 poll answered 43 01 01 07 \"40000\\r\\n\"");
  r = node.poll(0x8001, bytes(flow_poll));
  check(r.reply.size() == first_size && std::memcmp(r.reply.data(), first, first_size) == 0,
        "unacknowledged packet resent unchanged");
  const std::uint8_t flow_ack[] = {0x44, 0x01, 0x01, 0x30};
  const std::uint8_t expected_empty[] = {0x43, 0x01, 0x01, 0x00};
  r = node.poll(0x8001, bytes(flow_ack));
  check(r.reply.size() == sizeof(expected_empty) &&
            std::memcmp(r.reply.data(), expected_empty, sizeof(expected_empty)) == 0,
        "acknowledged with nothing new: 43 01 01 00");
  sh_write(g_failures == 0 ? "fw_can_selftest PASS\n" : "fw_can_selftest FAIL\n");
  return g_failures;
}
