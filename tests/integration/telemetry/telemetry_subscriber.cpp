// Subscriber process for the telemetry integration tests (focrt types, libs/telemetry endpoints):
//   telemetry_subscriber seq    DOMAIN ROBOT COUNT TIMEOUT_S  reliable motor_states reader; prints
//       "RESULT received <n> first <seq> last <seq> gaps <g> out_of_order <o> duplicates <d>"
//   telemetry_subscriber late   DOMAIN ROBOT TIMEOUT_S        joins late; prints the first supervisor
//       status and fault event it gets: "STATUS <seq> <state> <reason>", "FAULT <seq> <motor> <code>"
//   telemetry_subscriber stall  DOMAIN ROBOT SECONDS KIND     reliable motor_states reader (KIND keep_last
//       or keep_all) that never takes a sample; exits after SECONDS
// Each prints READY once its readers exist; seq also prints MATCHED once it has discovered a writer.
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "focrt/telemetry/endpoint.hpp"
#include "focrt/test/motor_states_subscriber.hpp"
#include "focrt/test/program_args.hpp"

namespace ft = focrt::telemetry;

namespace {

int run_seq(const ft::Participant& p, const std::string& robot, std::uint64_t count, double timeout_s) {
  auto r = focrt::test::open_motor_states_reader(p, robot);
  if (!r) return 3;
  // MATCHED once a writer is discovered, so a test can start its stream only then.
  for (int i = 0; i < 10000; ++i) {
    if (focrt::test::writer_matched(*r)) {
      std::printf("MATCHED\n");
      std::fflush(stdout);
      break;
    }
    dds_sleepfor(DDS_MSECS(1));
  }
  focrt::test::SeqCounter seq;
  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(timeout_s * 1e9);
  while (seq.received < count && dds_time() < deadline) {
    if (r->wait(DDS_MSECS(50)) != ft::Status::kOk) continue;
    r->take_each([&](const focrt_msg_MotorStates& s, const dds_sample_info_t&) { seq.add(s.seq); });
  }
  seq.print_result();
  return 0;
}

int run_late(const ft::Participant& p, const std::string& robot, double timeout_s) {
  std::string error;
  auto ss = ft::Reader<focrt_msg_SupervisorStatus>::create(
      p, ft::dds_topic_name(ft::TopicKind::kSupervisorStatus, robot),
      ft::qos_for(ft::TopicKind::kSupervisorStatus), &error);
  auto fe = ft::Reader<focrt_msg_FaultEvent>::create(p, ft::dds_topic_name(ft::TopicKind::kFaultEvent, robot),
                                                     ft::qos_for(ft::TopicKind::kFaultEvent), &error);
  if (!ss || !fe) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 3;
  }
  std::printf("READY\n");
  std::fflush(stdout);
  bool got_status = false, got_fault = false;
  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(timeout_s * 1e9);
  while ((!got_status || !got_fault) && dds_time() < deadline) {
    ss->take_each([&](const focrt_msg_SupervisorStatus& s, const dds_sample_info_t&) {
      if (got_status) return;
      got_status = true;
      std::printf("STATUS %" PRIu64 " %u %u\n", s.seq, s.state, s.fault_reason);
    });
    fe->take_each([&](const focrt_msg_FaultEvent& s, const dds_sample_info_t&) {
      if (got_fault) return;
      got_fault = true;
      std::printf("FAULT %" PRIu64 " %u %u\n", s.seq, s.motor_id, s.fault_code);
    });
    dds_sleepfor(DDS_MSECS(5));
  }
  return got_status && got_fault ? 0 : 1;
}

int run_stall(const ft::Participant& p, const std::string& robot, double seconds, const std::string& kind) {
  ft::QosSpec spec = ft::qos_for(ft::TopicKind::kMotorStates);
  std::string error;
  std::optional<ft::Reader<focrt_msg_MotorStates>> r;
  if (kind == "keep_all") {
    // A misconfigured subscriber: keep-all with a small resource limit, so its history fills and it stops
    // acknowledging. The C API is used directly because focrt's QoS table never produces keep-all.
    const dds_entity_t topic =
        dds_create_topic(p.handle(), &focrt_msg_MotorStates_desc,
                         ft::dds_topic_name(ft::TopicKind::kMotorStates, robot).c_str(), nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(q, 10, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    const dds_entity_t reader = dds_create_reader(p.handle(), topic, q, nullptr);
    dds_delete_qos(q);
    if (reader < 0) return 3;
  } else {
    r = ft::Reader<focrt_msg_MotorStates>::create(p, ft::dds_topic_name(ft::TopicKind::kMotorStates, robot),
                                                  spec, &error);
    if (!r) return 3;
  }
  std::printf("READY\n");
  std::fflush(stdout);
  dds_sleepfor(static_cast<dds_duration_t>(seconds * 1e9));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args;
  focrt::cli::OptionParser cli(
      "telemetry_subscriber",
      "  A DDS subscriber process for the telemetry tests (focrt types and endpoints).");
  cli.synopsis({"seq DOMAIN ROBOT COUNT TIMEOUT_S", "late DOMAIN ROBOT TIMEOUT_S",
                "stall DOMAIN ROBOT SECONDS KIND"})
      .positionals(&args, "ARG", 4, 5);
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  const std::string& mode = args[0];
  const bool five = mode == "seq" || mode == "stall";
  if (!((five && args.size() == 5) || (mode == "late" && args.size() == 4))) {
    std::fprintf(stderr,
                 "telemetry_subscriber: expected seq DOMAIN ROBOT COUNT TIMEOUT_S, late DOMAIN ROBOT "
                 "TIMEOUT_S or stall DOMAIN ROBOT SECONDS KIND\n");
    return 2;
  }
  const auto domain = focrt::test::whole_arg(cli, "DOMAIN", args[1], 232);
  const auto count =
      mode == "seq" ? focrt::test::whole_arg(cli, "COUNT", args[3]) : std::optional<std::uint64_t>(0);
  const auto seconds =
      focrt::test::number_arg(cli, mode == "stall" ? "SECONDS" : "TIMEOUT_S", args[mode == "seq" ? 4 : 3]);
  if (!domain || !count || !seconds) return 2;
  ft::DdsConfig config;
  config.domain_id = static_cast<std::uint32_t>(*domain);
  std::string error;
  auto p = ft::Participant::create(config, &error);
  if (!p) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 3;
  }
  const std::string& robot = args[2];
  if (mode == "seq") return run_seq(*p, robot, *count, *seconds);
  if (mode == "late") return run_late(*p, robot, *seconds);
  return run_stall(*p, robot, *seconds, args[4]);
}
