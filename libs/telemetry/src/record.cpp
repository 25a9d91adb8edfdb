#include <cinttypes>
#include <cstdio>

#include "focrt/telemetry/convert.hpp"
#include "focrt/telemetry/endpoint.hpp"
#include "focrt/telemetry/record_file.hpp"
#include "focrt/telemetry/tools.hpp"

namespace focrt::telemetry {
namespace {

template <class T>
std::optional<Reader<T>> make_reader(const Participant& p, TopicKind kind, const RecordOptions& opt,
                                     bool* ok) {
  QosSpec spec = qos_for(kind);
  // Keep-last readers deep enough to ride out a slow disk; still keep-last, so a stalled recorder never
  // holds up the bridge's writers.
  if (spec.reliable) spec.depth = std::max(spec.depth, opt.reader_depth);
  std::string error;
  auto r = Reader<T>::create(p, dds_topic_name(kind, opt.robot), spec, &error);
  if (!r) {
    std::fprintf(stderr, "focrt record: %s\n", error.c_str());
    *ok = false;
  }
  return r;
}

}  // namespace

int run_record(const RecordOptions& opt) {
  std::string error;
  auto participant = Participant::create(opt.dds, &error);
  if (!participant) {
    std::fprintf(stderr, "focrt record: %s\n", error.c_str());
    return 1;
  }
  bool ok = true;
  auto ms = make_reader<focrt_msg_MotorStates>(*participant, TopicKind::kMotorStates, opt, &ok);
  auto mc = make_reader<focrt_msg_MotorCommands>(*participant, TopicKind::kMotorCommands, opt, &ok);
  auto jc = make_reader<focrt_msg_JointCommands>(*participant, TopicKind::kJointCommands, opt, &ok);
  auto ss = make_reader<focrt_msg_SupervisorStatus>(*participant, TopicKind::kSupervisorStatus, opt, &ok);
  auto fe = make_reader<focrt_msg_FaultEvent>(*participant, TopicKind::kFaultEvent, opt, &ok);
  auto ls = make_reader<focrt_msg_LoopStats>(*participant, TopicKind::kLoopStats, opt, &ok);
  if (!ok) return 1;

  RecordHeader header;
  header.robot = opt.robot;
  header.started_monotonic_ns = monotonic_now_ns();
  header.started_realtime_ns = header.started_monotonic_ns + realtime_minus_monotonic_ns();
  auto writer = RecordWriter::open(opt.path, header, &error);
  if (!writer) {
    std::fprintf(stderr, "focrt record: %s\n", error.c_str());
    return 1;
  }

  // One waitset over all readers so the recorder sleeps until any topic has data.
  const dds_entity_t waitset = dds_create_waitset(participant->handle());
  const dds_entity_t readers[] = {ms->handle(), mc->handle(), jc->handle(),
                                  ss->handle(), fe->handle(), ls->handle()};
  for (dds_entity_t r : readers) {
    const dds_entity_t cond = dds_create_readcondition(r, DDS_ANY_STATE);
    if (cond < 0 || dds_waitset_attach(waitset, cond, 0) < 0) {
      std::fprintf(stderr, "focrt record: cannot set up the waitset\n");
      return 1;
    }
  }
  std::fprintf(opt.log, "focrt record: recording robot '%s' (domain %u) to %s, Ctrl-C to stop\n",
               opt.robot.c_str(), participant->domain_id(), opt.path.c_str());

  std::uint64_t samples = 0;
  bool write_ok = true;
  auto sink = [&](const auto& sample, const dds_sample_info_t&) {
    write_ok = writer->write(sample, monotonic_now_ns()) && write_ok;
    ++samples;
  };
  const std::int64_t start = monotonic_now_ns();
  std::int64_t last_flush = start;
  for (;;) {
    if (opt.should_stop && opt.should_stop()) break;
    const std::int64_t now = monotonic_now_ns();
    if (opt.duration_s > 0.0 && static_cast<double>(now - start) * 1e-9 >= opt.duration_s) break;
    (void)dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    // Drain everything pending (take_each hands out at most a batch per call).
    for (bool more = true; more;) {
      more = false;
      more |= ms->take_each(sink) > 0;
      more |= mc->take_each(sink) > 0;
      more |= jc->take_each(sink) > 0;
      more |= ss->take_each(sink) > 0;
      more |= fe->take_each(sink) > 0;
      more |= ls->take_each(sink) > 0;
    }
    if (!write_ok) {
      std::fprintf(stderr, "focrt record: write to %s failed (disk full?)\n", opt.path.c_str());
      return 1;
    }
    if (now - last_flush > 1'000'000'000) {
      (void)writer->flush();
      last_flush = now;
    }
  }
  (void)dds_delete(waitset);
  if (!writer->flush()) {
    std::fprintf(stderr, "focrt record: flush of %s failed\n", opt.path.c_str());
    return 1;
  }
  std::fprintf(opt.log, "focrt record: %" PRIu64 " samples, %" PRIu64 " lines written to %s\n", samples,
               writer->lines_written(), opt.path.c_str());
  return 0;
}

}  // namespace focrt::telemetry
