// Pieces of the DDS motor-state subscriber processes the telemetry tests start (telemetry_subscriber,
// dds_motor_states_reader): the reader on a robot's motor_states topic with the topic table's QoS, the
// "a writer is matched" check, and the sequence counter behind their RESULT line. Header-only; its users
// link focrt::telemetry.
#pragma once

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include "focrt/telemetry/endpoint.hpp"

namespace focrt::test {

using MotorStatesReader = telemetry::Reader<focrt_msg_MotorStates>;

// The reader of `robot`'s motor_states; prints READY on stdout once it exists (the tests wait for that
// line), or the error on stderr and returns nothing.
inline std::optional<MotorStatesReader> open_motor_states_reader(const telemetry::Participant& p,
                                                                 const std::string& robot) {
  std::string error;
  auto r = MotorStatesReader::create(p, telemetry::dds_topic_name(telemetry::TopicKind::kMotorStates, robot),
                                     telemetry::qos_for(telemetry::TopicKind::kMotorStates), &error);
  if (!r) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return std::nullopt;
  }
  std::printf("READY\n");
  std::fflush(stdout);
  return r;
}

inline bool writer_matched(const MotorStatesReader& r) {
  dds_subscription_matched_status_t st{};
  return dds_get_subscription_matched_status(r.handle(), &st) >= 0 && st.current_count > 0;
}

// Counts the sequence numbers a subscriber takes against the highest one seen so far: numbers skipped
// above it are gaps, one equal to it a duplicate, one below it out of order.
struct SeqCounter {
  std::uint64_t received = 0, first = 0, last = 0, gaps = 0, out_of_order = 0, duplicates = 0;

  void add(std::uint64_t seq) {
    if (received == 0) {
      first = seq;
    } else if (seq > last + 1) {
      gaps += seq - last - 1;
    } else if (seq == last) {
      ++duplicates;
    } else if (seq < last) {
      ++out_of_order;
    }
    if (received == 0 || seq > last) last = seq;
    ++received;
  }

  // "RESULT received <n> first <seq> last <seq> gaps <g> out_of_order <o> duplicates <d>" on stdout.
  void print_result() const {
    std::printf("RESULT received %" PRIu64 " first %" PRIu64 " last %" PRIu64 " gaps %" PRIu64
                " out_of_order %" PRIu64 " duplicates %" PRIu64 "\n",
                received, first, last, gaps, out_of_order, duplicates);
    std::fflush(stdout);
  }
};

}  // namespace focrt::test
