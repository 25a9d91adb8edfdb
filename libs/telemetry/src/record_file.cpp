#include "focrt/telemetry/record_file.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string_view>
#include <utility>

namespace focrt::telemetry {
namespace {

constexpr const char* kColumnsMS =
    "recv_ns seq sample_time_ns publish_time_ns dds_publish_time_ns index id joint_name mode fault stale "
    "position_rad velocity_rad_s torque_Nm q_current_A d_current_A voltage_V motor_temp_C board_temp_C";
constexpr const char* kColumnsMC =
    "recv_ns seq source_seq source_sample_time_ns publish_time_ns dds_publish_time_ns index id mode limited "
    "position_rad velocity_rad_s feedforward_torque_Nm kp_scale kd_scale max_torque_Nm q_current_A "
    "d_current_A";
constexpr const char* kColumnsJC =
    "recv_ns seq source_seq source_sample_time_ns publish_time_ns dds_publish_time_ns index motor_id "
    "joint_name "
    "mode position_rad velocity_rad_s feedforward_torque_Nm kp_scale kd_scale max_torque_Nm";
constexpr const char* kColumnsSS =
    "recv_ns seq publish_time_ns dds_publish_time_ns state safe_action fault_reason faulted_motor_id "
    "fault_code "
    "fault_time_ns last_heartbeat_age_ns commands_limited setpoints_vetted setpoints_clamped "
    "setpoints_rejected last_setpoint_clamp_motor_id last_setpoint_clamp_field "
    "last_setpoint_clamp_requested last_setpoint_clamp_applied";
constexpr const char* kColumnsFE =
    "recv_ns seq time_ns dds_publish_time_ns source motor_id fault_code fault_reason supervisor_state "
    "description";
constexpr const char* kColumnsLS =
    "recv_ns process pid seq publish_time_ns dds_publish_time_ns period_ns cycles overruns missed_periods "
    "deadline_misses dropped_samples realtime wake_p50_ns wake_p99_ns wake_max_ns cycle_p50_ns cycle_p99_ns "
    "cycle_max_ns";

std::size_t count_columns(const char* cols) {
  std::size_t n = 1;
  for (const char* p = cols; *p; ++p) n += (*p == ' ');
  return n;
}

// One CSV line under construction.
class Line {
 public:
  explicit Line(const char* tag) : s_(tag) { s_.reserve(256); }
  Line& i(std::int64_t v) {
    char b[32];
    std::snprintf(b, sizeof b, ",%" PRId64, v);
    s_ += b;
    return *this;
  }
  Line& u(std::uint64_t v) {
    char b[32];
    std::snprintf(b, sizeof b, ",%" PRIu64, v);
    s_ += b;
    return *this;
  }
  Line& d(double v) {
    char b[40];
    std::snprintf(b, sizeof b, ",%.17g", v);
    s_ += b;
    return *this;
  }
  Line& t(const char* text) {
    s_ += ',';
    for (const char* p = text; *p; ++p) {
      const char c = *p;
      s_ += c == ',' ? ';' : (c == '\n' || c == '\r') ? ' ' : c;
    }
    return *this;
  }
  const std::string& str() const { return s_; }

 private:
  std::string s_;
};

// Cursor over the fields of one parsed line.
class Fields {
 public:
  Fields(std::vector<std::string_view> f) : f_(std::move(f)) {}
  std::size_t size() const { return f_.size(); }
  bool ok() const { return ok_; }
  std::int64_t i() {
    const std::string s(next());
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    check(end, s);
    return v;
  }
  std::uint64_t u() {
    const std::string s(next());
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    check(end, s);
    return v;
  }
  std::uint32_t u32() { return static_cast<std::uint32_t>(u()); }
  double d() {
    const std::string s(next());
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') ok_ = false;
    return v;
  }
  std::string t() { return std::string(next()); }

 private:
  std::string_view next() {
    if (pos_ >= f_.size()) {
      ok_ = false;
      return {};
    }
    return f_[pos_++];
  }
  void check(const char* end, const std::string& s) {
    if (s.empty() || *end != '\0' || errno == ERANGE) ok_ = false;
  }
  std::vector<std::string_view> f_;
  std::size_t pos_ = 1;  // field 0 is the tag
  bool ok_ = true;
};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

}  // namespace

std::optional<RecordWriter> RecordWriter::open(const std::string& path, const RecordHeader& header,
                                               std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    if (error) *error = "cannot open " + path + " for writing: " + std::strerror(errno);
    return std::nullopt;
  }
  RecordWriter w(f);
  w.line("# focrt-record " + std::to_string(kRecordFormatVersion));
  w.line("# robot " + header.robot);
  w.line("# started_realtime_ns " + std::to_string(header.started_realtime_ns));
  w.line("# started_monotonic_ns " + std::to_string(header.started_monotonic_ns));
  w.line(std::string("#columns MS ") + kColumnsMS);
  w.line(std::string("#columns MC ") + kColumnsMC);
  w.line(std::string("#columns JC ") + kColumnsJC);
  w.line(std::string("#columns SS ") + kColumnsSS);
  w.line(std::string("#columns FE ") + kColumnsFE);
  w.line(std::string("#columns LS ") + kColumnsLS);
  w.lines_ = 0;
  if (!w.ok_) {
    if (error) *error = "cannot write the header of " + path;
    return std::nullopt;
  }
  return w;
}

RecordWriter::RecordWriter(RecordWriter&& other) noexcept
    : file_(std::exchange(other.file_, nullptr)), ok_(other.ok_), lines_(other.lines_) {}

RecordWriter::~RecordWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

bool RecordWriter::line(const std::string& text) {
  if (!ok_) return false;
  if (std::fputs(text.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF) ok_ = false;
  if (ok_) ++lines_;
  return ok_;
}

bool RecordWriter::flush() {
  if (ok_ && std::fflush(file_) != 0) ok_ = false;
  return ok_;
}

bool RecordWriter::write(const focrt_msg_MotorStates& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.motors._length; ++k) {
    const auto& m = s.motors._buffer[k];
    Line l("MS");
    l.i(recv_ns).u(s.seq).i(s.sample_time_ns).i(s.publish_time_ns).i(s.dds_publish_time_ns).u(k).u(m.id);
    l.t(m.joint_name).u(m.mode).u(m.fault).u(m.stale ? 1 : 0);
    l.d(m.position_rad).d(m.velocity_rad_s).d(m.torque_Nm).d(m.q_current_A).d(m.d_current_A).d(m.voltage_V);
    l.d(m.motor_temp_C).d(m.board_temp_C);
    if (!line(l.str())) return false;
  }
  return ok_;
}

bool RecordWriter::write(const focrt_msg_MotorCommands& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.motors._length; ++k) {
    const auto& m = s.motors._buffer[k];
    Line l("MC");
    l.i(recv_ns)
        .u(s.seq)
        .u(s.source_seq)
        .i(s.source_sample_time_ns)
        .i(s.publish_time_ns)
        .i(s.dds_publish_time_ns);
    l.u(k).u(m.id).u(m.mode).u(m.limited ? 1 : 0);
    l.d(m.position_rad).d(m.velocity_rad_s).d(m.feedforward_torque_Nm).d(m.kp_scale).d(m.kd_scale);
    l.d(m.max_torque_Nm).d(m.q_current_A).d(m.d_current_A);
    if (!line(l.str())) return false;
  }
  return ok_;
}

bool RecordWriter::write(const focrt_msg_JointCommands& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.joints._length; ++k) {
    const auto& j = s.joints._buffer[k];
    Line l("JC");
    l.i(recv_ns)
        .u(s.seq)
        .u(s.source_seq)
        .i(s.source_sample_time_ns)
        .i(s.publish_time_ns)
        .i(s.dds_publish_time_ns);
    l.u(k).u(j.motor_id).t(j.joint_name).u(j.mode);
    l.d(j.position_rad).d(j.velocity_rad_s).d(j.feedforward_torque_Nm).d(j.kp_scale).d(j.kd_scale);
    l.d(j.max_torque_Nm);
    if (!line(l.str())) return false;
  }
  return ok_;
}

bool RecordWriter::write(const focrt_msg_SupervisorStatus& s, std::int64_t recv_ns) {
  Line l("SS");
  l.i(recv_ns).u(s.seq).i(s.publish_time_ns).i(s.dds_publish_time_ns).u(s.state).u(s.safe_action);
  l.u(s.fault_reason).u(s.faulted_motor_id).u(s.fault_code).i(s.fault_time_ns).i(s.last_heartbeat_age_ns);
  l.u(s.commands_limited).u(s.setpoints_vetted).u(s.setpoints_clamped).u(s.setpoints_rejected);
  l.u(s.last_setpoint_clamp_motor_id).u(s.last_setpoint_clamp_field);
  l.d(s.last_setpoint_clamp_requested).d(s.last_setpoint_clamp_applied);
  return line(l.str());
}

bool RecordWriter::write(const focrt_msg_FaultEvent& s, std::int64_t recv_ns) {
  Line l("FE");
  l.i(recv_ns).u(s.seq).i(s.time_ns).i(s.dds_publish_time_ns).u(s.source).u(s.motor_id).u(s.fault_code);
  l.u(s.fault_reason).u(s.supervisor_state).t(s.description);
  return line(l.str());
}

bool RecordWriter::write(const focrt_msg_LoopStats& s, std::int64_t recv_ns) {
  Line l("LS");
  l.i(recv_ns).t(s.process).u(s.pid).u(s.seq).i(s.publish_time_ns).i(s.dds_publish_time_ns).i(s.period_ns);
  l.u(s.cycles)
      .u(s.overruns)
      .u(s.missed_periods)
      .u(s.deadline_misses)
      .u(s.dropped_samples)
      .u(s.realtime ? 1 : 0);
  l.i(s.wake_latency.p50_ns).i(s.wake_latency.p99_ns).i(s.wake_latency.max_ns);
  l.i(s.cycle_time.p50_ns).i(s.cycle_time.p99_ns).i(s.cycle_time.max_ns);
  return line(l.str());
}

std::optional<Recording> read_recording(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open " + path + ": " + std::strerror(errno);
    return std::nullopt;
  }
  Recording rec;
  std::string text;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& why) {
    if (error) *error = path + ":" + std::to_string(line_no) + ": " + why;
    return std::nullopt;
  };
  while (std::getline(in, text)) {
    ++line_no;
    if (line_no == 1) {
      const std::string magic = "# focrt-record ";
      if (text.rfind(magic, 0) != 0) return fail("not a focrt record file (no '# focrt-record' line)");
      rec.header.version = std::atoi(text.c_str() + magic.size());
      if (rec.header.version != kRecordFormatVersion) {
        return fail("record format version " + std::to_string(rec.header.version) + ", this tool reads " +
                    std::to_string(kRecordFormatVersion));
      }
      continue;
    }
    if (text.empty()) continue;
    if (text[0] == '#') {
      if (text.rfind("# robot ", 0) == 0) rec.header.robot = text.substr(8);
      if (text.rfind("# started_realtime_ns ", 0) == 0)
        rec.header.started_realtime_ns = std::atoll(text.c_str() + 22);
      if (text.rfind("# started_monotonic_ns ", 0) == 0) {
        rec.header.started_monotonic_ns = std::atoll(text.c_str() + 23);
      }
      continue;
    }
    Fields f(split(text));
    const std::string_view tag = std::string_view(text).substr(0, text.find(','));
    auto expect = [&](const char* cols) { return f.size() == count_columns(cols) + 1; };
    if (tag == "MS") {
      if (!expect(kColumnsMS)) return fail("MS line has " + std::to_string(f.size() - 1) + " fields");
      MotorStateRow r;
      r.recv_ns = f.i();
      r.seq = f.u();
      r.sample_time_ns = f.i();
      r.publish_time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.index = f.u32();
      r.id = f.u32();
      r.joint_name = f.t();
      r.mode = f.u32();
      r.fault = f.u32();
      r.stale = f.u32();
      r.position_rad = f.d();
      r.velocity_rad_s = f.d();
      r.torque_Nm = f.d();
      r.q_current_A = f.d();
      r.d_current_A = f.d();
      r.voltage_V = f.d();
      r.motor_temp_C = f.d();
      r.board_temp_C = f.d();
      if (!f.ok()) return fail("malformed MS line");
      rec.motor_states.push_back(std::move(r));
    } else if (tag == "MC") {
      if (!expect(kColumnsMC)) return fail("MC line has " + std::to_string(f.size() - 1) + " fields");
      MotorCommandRow r;
      r.recv_ns = f.i();
      r.seq = f.u();
      r.source_seq = f.u();
      r.source_sample_time_ns = f.i();
      r.publish_time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.index = f.u32();
      r.id = f.u32();
      r.mode = f.u32();
      r.limited = f.u32();
      r.position_rad = f.d();
      r.velocity_rad_s = f.d();
      r.feedforward_torque_Nm = f.d();
      r.kp_scale = f.d();
      r.kd_scale = f.d();
      r.max_torque_Nm = f.d();
      r.q_current_A = f.d();
      r.d_current_A = f.d();
      if (!f.ok()) return fail("malformed MC line");
      rec.motor_commands.push_back(r);
    } else if (tag == "JC") {
      if (!expect(kColumnsJC)) return fail("JC line has " + std::to_string(f.size() - 1) + " fields");
      JointCommandRow r;
      r.recv_ns = f.i();
      r.seq = f.u();
      r.source_seq = f.u();
      r.source_sample_time_ns = f.i();
      r.publish_time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.index = f.u32();
      r.motor_id = f.u32();
      r.joint_name = f.t();
      r.mode = f.u32();
      r.position_rad = f.d();
      r.velocity_rad_s = f.d();
      r.feedforward_torque_Nm = f.d();
      r.kp_scale = f.d();
      r.kd_scale = f.d();
      r.max_torque_Nm = f.d();
      if (!f.ok()) return fail("malformed JC line");
      rec.joint_commands.push_back(std::move(r));
    } else if (tag == "SS") {
      if (!expect(kColumnsSS)) return fail("SS line has " + std::to_string(f.size() - 1) + " fields");
      SupervisorStatusRow r;
      r.recv_ns = f.i();
      r.seq = f.u();
      r.publish_time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.state = f.u32();
      r.safe_action = f.u32();
      r.fault_reason = f.u32();
      r.faulted_motor_id = f.u32();
      r.fault_code = f.u32();
      r.fault_time_ns = f.i();
      r.last_heartbeat_age_ns = f.i();
      r.commands_limited = f.u();
      r.setpoints_vetted = f.u();
      r.setpoints_clamped = f.u();
      r.setpoints_rejected = f.u();
      r.last_setpoint_clamp_motor_id = f.u32();
      r.last_setpoint_clamp_field = f.u32();
      r.last_setpoint_clamp_requested = f.d();
      r.last_setpoint_clamp_applied = f.d();
      if (!f.ok()) return fail("malformed SS line");
      rec.supervisor_status.push_back(r);
    } else if (tag == "FE") {
      if (!expect(kColumnsFE)) return fail("FE line has " + std::to_string(f.size() - 1) + " fields");
      FaultEventRow r;
      r.recv_ns = f.i();
      r.seq = f.u();
      r.time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.source = f.u32();
      r.motor_id = f.u32();
      r.fault_code = f.u32();
      r.fault_reason = f.u32();
      r.supervisor_state = f.u32();
      r.description = f.t();
      if (!f.ok()) return fail("malformed FE line");
      rec.faults.push_back(std::move(r));
    } else if (tag == "LS") {
      if (!expect(kColumnsLS)) return fail("LS line has " + std::to_string(f.size() - 1) + " fields");
      LoopStatsRow r;
      r.recv_ns = f.i();
      r.process = f.t();
      r.pid = f.u32();
      r.seq = f.u();
      r.publish_time_ns = f.i();
      r.dds_publish_time_ns = f.i();
      r.period_ns = f.i();
      r.cycles = f.u();
      r.overruns = f.u();
      r.missed_periods = f.u();
      r.deadline_misses = f.u();
      r.dropped_samples = f.u();
      r.realtime = f.u32();
      r.wake_p50_ns = f.i();
      r.wake_p99_ns = f.i();
      r.wake_max_ns = f.i();
      r.cycle_p50_ns = f.i();
      r.cycle_p99_ns = f.i();
      r.cycle_max_ns = f.i();
      if (!f.ok()) return fail("malformed LS line");
      rec.loop_stats.push_back(std::move(r));
    } else {
      return fail("unknown record tag '" + std::string(tag) + "'");
    }
  }
  if (line_no == 0) return fail("empty file");
  return rec;
}

}  // namespace focrt::telemetry
