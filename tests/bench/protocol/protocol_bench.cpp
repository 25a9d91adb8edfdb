// Encode and decode cost per frame of the moteus protocol layer: a typical position command + query frame
// (client encode, server decode + apply + reply), and a typical reply (server encode, client decode).
#include <cstdint>

#include <benchmark/benchmark.h>

#include "focrt/protocol/protocol.hpp"

namespace {

using namespace focrt::protocol;

struct TelemetryHandler {
  float last = 0.0f;
  std::uint32_t write_register(std::uint16_t, float v) {
    last = v;
    return 0;
  }
  ReadResult<float> read_register(std::uint16_t reg) { return {0.001f * static_cast<float>(reg) + last, 0}; }
};

PositionCommand<double> typical_command() {
  PositionCommand<double> c;
  c.position_rev = 0.25;
  c.velocity_rev_s = 0.5;
  c.feedforward_torque_Nm = 0.1;
  c.kp_scale = 1.0;
  c.kd_scale = 1.0;
  c.maximum_torque_Nm = 2.0;
  c.watchdog_timeout_s = 0.1;
  return c;
}

FrameWriter typical_command_frame() {
  FrameWriter w;
  (void)add_position(w, typical_command());
  (void)add_query(w);
  w.finish();
  return w;
}

void BM_EncodePositionCommandAndQuery(benchmark::State& state) {
  const PositionCommand<double> c = typical_command();
  for (auto _ : state) {
    FrameWriter w;
    benchmark::DoNotOptimize(add_position(w, c));
    benchmark::DoNotOptimize(add_query(w));
    benchmark::DoNotOptimize(w.finish().data());
  }
  state.counters["bytes"] = static_cast<double>(typical_command_frame().size());
}
BENCHMARK(BM_EncodePositionCommandAndQuery);

void BM_DecodeCommandFrame(benchmark::State& state) {
  const FrameWriter w = typical_command_frame();
  ParsedFrame f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.parse(w.data()));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DecodeCommandFrame);

// Server side, float as on the MCU: validate, apply 8 writes, read 7 registers, build the reply.
void BM_ServeCommandFrame(benchmark::State& state) {
  const FrameWriter w = typical_command_frame();
  TelemetryHandler h;
  RegisterServer<TelemetryHandler, float> server(h, 1);
  for (auto _ : state) {
    const ServeResult r = server.serve(0x8001, w.data());
    benchmark::DoNotOptimize(r.reply.data());
  }
}
BENCHMARK(BM_ServeCommandFrame);

void BM_DecodeReplyToServoState(benchmark::State& state) {
  const FrameWriter w = typical_command_frame();
  TelemetryHandler h;
  RegisterServer<TelemetryHandler, float> server(h, 1);
  const ServeResult r = server.serve(0x8001, w.data());
  for (auto _ : state) {
    ServoState<double> s;
    benchmark::DoNotOptimize(parse_servo_reply(r.reply, s));
    benchmark::DoNotOptimize(s.position_rev);
  }
  state.counters["bytes"] = static_cast<double>(r.reply.size());
}
BENCHMARK(BM_DecodeReplyToServoState);

void BM_EncodeScaledValueFloat(benchmark::State& state) {
  float x = 0.1234f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_value<float>(Scaling::kPosition, ValueType::kInt16, x));
    x += 1e-6f;
  }
}
BENCHMARK(BM_EncodeScaledValueFloat);

}  // namespace
