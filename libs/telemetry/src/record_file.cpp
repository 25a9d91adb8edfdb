#include "focrt/telemetry/record_file.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>
#include <variant>

namespace focrt::telemetry {
namespace {

// The record layout, once: per tag, its columns in file order, each naming the row field it holds. The
// writer formats a row by this table, the reader parses one by it, and the #columns header lines list it.
template <class Row>
struct Column {
  const char* name;
  std::variant<std::int64_t Row::*, std::uint64_t Row::*, std::uint32_t Row::*, double Row::*,
               std::string Row::*>
      field;
};

template <class Row>
struct Table {
  const char* tag;
  std::span<const Column<Row>> columns;
  std::vector<Row> Recording::*rows;
};

using MS = MotorStateRow;
constexpr Column<MS> kColumnsMS[] = {{"recv_ns", &MS::recv_ns},
                                     {"seq", &MS::seq},
                                     {"sample_time_ns", &MS::sample_time_ns},
                                     {"publish_time_ns", &MS::publish_time_ns},
                                     {"dds_publish_time_ns", &MS::dds_publish_time_ns},
                                     {"index", &MS::index},
                                     {"id", &MS::id},
                                     {"joint_name", &MS::joint_name},
                                     {"mode", &MS::mode},
                                     {"fault", &MS::fault},
                                     {"stale", &MS::stale},
                                     {"position_rad", &MS::position_rad},
                                     {"velocity_rad_s", &MS::velocity_rad_s},
                                     {"torque_Nm", &MS::torque_Nm},
                                     {"q_current_A", &MS::q_current_A},
                                     {"d_current_A", &MS::d_current_A},
                                     {"voltage_V", &MS::voltage_V},
                                     {"motor_temp_C", &MS::motor_temp_C},
                                     {"board_temp_C", &MS::board_temp_C}};

using MC = MotorCommandRow;
constexpr Column<MC> kColumnsMC[] = {{"recv_ns", &MC::recv_ns},
                                     {"seq", &MC::seq},
                                     {"source_seq", &MC::source_seq},
                                     {"source_sample_time_ns", &MC::source_sample_time_ns},
                                     {"publish_time_ns", &MC::publish_time_ns},
                                     {"dds_publish_time_ns", &MC::dds_publish_time_ns},
                                     {"index", &MC::index},
                                     {"id", &MC::id},
                                     {"mode", &MC::mode},
                                     {"limited", &MC::limited},
                                     {"position_rad", &MC::position_rad},
                                     {"velocity_rad_s", &MC::velocity_rad_s},
                                     {"feedforward_torque_Nm", &MC::feedforward_torque_Nm},
                                     {"kp_scale", &MC::kp_scale},
                                     {"kd_scale", &MC::kd_scale},
                                     {"max_torque_Nm", &MC::max_torque_Nm},
                                     {"q_current_A", &MC::q_current_A},
                                     {"d_current_A", &MC::d_current_A}};

using JC = JointCommandRow;
constexpr Column<JC> kColumnsJC[] = {{"recv_ns", &JC::recv_ns},
                                     {"seq", &JC::seq},
                                     {"source_seq", &JC::source_seq},
                                     {"source_sample_time_ns", &JC::source_sample_time_ns},
                                     {"publish_time_ns", &JC::publish_time_ns},
                                     {"dds_publish_time_ns", &JC::dds_publish_time_ns},
                                     {"index", &JC::index},
                                     {"motor_id", &JC::motor_id},
                                     {"joint_name", &JC::joint_name},
                                     {"mode", &JC::mode},
                                     {"position_rad", &JC::position_rad},
                                     {"velocity_rad_s", &JC::velocity_rad_s},
                                     {"feedforward_torque_Nm", &JC::feedforward_torque_Nm},
                                     {"kp_scale", &JC::kp_scale},
                                     {"kd_scale", &JC::kd_scale},
                                     {"max_torque_Nm", &JC::max_torque_Nm}};

using SS = SupervisorStatusRow;
constexpr Column<SS> kColumnsSS[] = {{"recv_ns", &SS::recv_ns},
                                     {"seq", &SS::seq},
                                     {"publish_time_ns", &SS::publish_time_ns},
                                     {"dds_publish_time_ns", &SS::dds_publish_time_ns},
                                     {"state", &SS::state},
                                     {"safe_action", &SS::safe_action},
                                     {"fault_reason", &SS::fault_reason},
                                     {"faulted_motor_id", &SS::faulted_motor_id},
                                     {"fault_code", &SS::fault_code},
                                     {"fault_time_ns", &SS::fault_time_ns},
                                     {"last_heartbeat_age_ns", &SS::last_heartbeat_age_ns},
                                     {"commands_limited", &SS::commands_limited},
                                     {"setpoints_vetted", &SS::setpoints_vetted},
                                     {"setpoints_clamped", &SS::setpoints_clamped},
                                     {"setpoints_rejected", &SS::setpoints_rejected},
                                     {"last_setpoint_clamp_motor_id", &SS::last_setpoint_clamp_motor_id},
                                     {"last_setpoint_clamp_field", &SS::last_setpoint_clamp_field},
                                     {"last_setpoint_clamp_requested", &SS::last_setpoint_clamp_requested},
                                     {"last_setpoint_clamp_applied", &SS::last_setpoint_clamp_applied}};

using FE = FaultEventRow;
constexpr Column<FE> kColumnsFE[] = {{"recv_ns", &FE::recv_ns},
                                     {"seq", &FE::seq},
                                     {"time_ns", &FE::time_ns},
                                     {"dds_publish_time_ns", &FE::dds_publish_time_ns},
                                     {"source", &FE::source},
                                     {"motor_id", &FE::motor_id},
                                     {"fault_code", &FE::fault_code},
                                     {"fault_reason", &FE::fault_reason},
                                     {"supervisor_state", &FE::supervisor_state},
                                     {"description", &FE::description}};

using LS = LoopStatsRow;
constexpr Column<LS> kColumnsLS[] = {{"recv_ns", &LS::recv_ns},
                                     {"process", &LS::process},
                                     {"pid", &LS::pid},
                                     {"seq", &LS::seq},
                                     {"publish_time_ns", &LS::publish_time_ns},
                                     {"dds_publish_time_ns", &LS::dds_publish_time_ns},
                                     {"period_ns", &LS::period_ns},
                                     {"cycles", &LS::cycles},
                                     {"overruns", &LS::overruns},
                                     {"missed_periods", &LS::missed_periods},
                                     {"deadline_misses", &LS::deadline_misses},
                                     {"dropped_samples", &LS::dropped_samples},
                                     {"realtime", &LS::realtime},
                                     {"wake_p50_ns", &LS::wake_p50_ns},
                                     {"wake_p99_ns", &LS::wake_p99_ns},
                                     {"wake_max_ns", &LS::wake_max_ns},
                                     {"cycle_p50_ns", &LS::cycle_p50_ns},
                                     {"cycle_p99_ns", &LS::cycle_p99_ns},
                                     {"cycle_max_ns", &LS::cycle_max_ns}};

// Every tag, in the order of the #columns lines.
constexpr std::tuple kTables{Table<MS>{"MS", kColumnsMS, &Recording::motor_states},
                             Table<MC>{"MC", kColumnsMC, &Recording::motor_commands},
                             Table<JC>{"JC", kColumnsJC, &Recording::joint_commands},
                             Table<SS>{"SS", kColumnsSS, &Recording::supervisor_status},
                             Table<FE>{"FE", kColumnsFE, &Recording::faults},
                             Table<LS>{"LS", kColumnsLS, &Recording::loop_stats}};

template <class Row>
const Table<Row>& table_for() {
  return std::get<Table<Row>>(kTables);
}

template <class Row>
std::string columns_line(const Table<Row>& t) {
  std::string s = std::string("#columns ") + t.tag;
  for (const Column<Row>& c : t.columns) s += std::string(" ") + c.name;
  return s;
}

// ",text" with ',' as ';' and line breaks as ' '. Not inlined: inlined into format_row for a row without
// text columns, GCC 12 at -O3 warns about the never-taken text branch (-Wmaybe-uninitialized).
[[gnu::noinline]] void append_text(std::string& s, const std::string& text) {
  s += ',';
  for (const char ch : text) s += ch == ',' ? ';' : (ch == '\n' || ch == '\r') ? ' ' : ch;
}

// One CSV line: the tag, then every column of the row. Integers in decimal, doubles with 17 significant
// digits (they read back bit-exact), text with ',' as ';' and line breaks as ' '.
template <class Row>
std::string format_row(const Row& r) {
  const Table<Row>& t = table_for<Row>();
  std::string s = t.tag;
  s.reserve(256);
  for (const Column<Row>& c : t.columns) {
    char b[40];
    std::visit(
        [&](auto member) {
          const auto& v = r.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::string>) {
            append_text(s, v);
            return;
          } else if constexpr (std::is_same_v<V, double>) {
            std::snprintf(b, sizeof b, ",%.17g", v);
          } else if constexpr (std::is_same_v<V, std::int64_t>) {
            std::snprintf(b, sizeof b, ",%" PRId64, v);
          } else {
            std::snprintf(b, sizeof b, ",%" PRIu64, static_cast<std::uint64_t>(v));
          }
          s += b;
        },
        c.field);
  }
  return s;
}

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

// Parses the fields after the tag into a row of table t; false if their number or any of them is wrong.
template <class Row>
bool parse_row(const Table<Row>& t, Fields& f, Row& r) {
  for (const Column<Row>& c : t.columns) {
    std::visit(
        [&](auto member) {
          auto& v = r.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::string>) {
            v = f.t();
          } else if constexpr (std::is_same_v<V, double>) {
            v = f.d();
          } else if constexpr (std::is_same_v<V, std::int64_t>) {
            v = f.i();
          } else if constexpr (std::is_same_v<V, std::uint32_t>) {
            v = f.u32();
          } else {
            v = f.u();
          }
        },
        c.field);
  }
  return f.ok();
}

// If `tag` is table t's, parses the line into rec (an error message in *why when it is malformed).
template <class Row>
bool read_if_tag(const Table<Row>& t, std::string_view tag, Fields& f, Recording& rec, std::string* why) {
  if (tag != t.tag) return false;
  if (f.size() != t.columns.size() + 1) {
    *why = std::string(t.tag) + " line has " + std::to_string(f.size() - 1) + " fields";
    return true;
  }
  Row r;
  if (!parse_row(t, f, r)) {
    *why = std::string("malformed ") + t.tag + " line";
    return true;
  }
  (rec.*t.rows).push_back(std::move(r));
  return true;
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
  std::apply([&](const auto&... t) { (w.line(columns_line(t)), ...); }, kTables);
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

// The rows of each message, field for field (a line per motor or joint for the arrays).
bool RecordWriter::write(const focrt_msg_MotorStates& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.motors._length; ++k) {
    const auto& m = s.motors._buffer[k];
    const MotorStateRow r{recv_ns,
                          s.seq,
                          s.sample_time_ns,
                          s.publish_time_ns,
                          s.dds_publish_time_ns,
                          k,
                          m.id,
                          m.joint_name,
                          m.mode,
                          m.fault,
                          m.stale ? 1u : 0u,
                          m.position_rad,
                          m.velocity_rad_s,
                          m.torque_Nm,
                          m.q_current_A,
                          m.d_current_A,
                          m.voltage_V,
                          m.motor_temp_C,
                          m.board_temp_C};
    if (!line(format_row(r))) return false;
  }
  return ok_;
}

namespace {

// The parts of an MC or JC row that come from the stream and from the entry's targets.
template <class Stream>
CommandRowHeader command_row_header(const Stream& s, std::int64_t recv_ns, std::uint32_t index) {
  return {recv_ns, s.seq, s.source_seq, s.source_sample_time_ns, s.publish_time_ns, s.dds_publish_time_ns,
          index};
}

template <class Entry>
CommandTargets command_targets(const Entry& e) {
  return {e.position_rad, e.velocity_rad_s, e.feedforward_torque_Nm, e.kp_scale, e.kd_scale, e.max_torque_Nm};
}

}  // namespace

bool RecordWriter::write(const focrt_msg_MotorCommands& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.motors._length; ++k) {
    const auto& m = s.motors._buffer[k];
    const MotorCommandRow r{{command_row_header(s, recv_ns, k)},
                            {command_targets(m)},
                            m.id,
                            m.mode,
                            m.limited ? 1u : 0u,
                            m.q_current_A,
                            m.d_current_A};
    if (!line(format_row(r))) return false;
  }
  return ok_;
}

bool RecordWriter::write(const focrt_msg_JointCommands& s, std::int64_t recv_ns) {
  for (std::uint32_t k = 0; k < s.joints._length; ++k) {
    const auto& j = s.joints._buffer[k];
    const JointCommandRow r{
        {command_row_header(s, recv_ns, k)}, {command_targets(j)}, j.motor_id, j.joint_name, j.mode};
    if (!line(format_row(r))) return false;
  }
  return ok_;
}

bool RecordWriter::write(const focrt_msg_SupervisorStatus& s, std::int64_t recv_ns) {
  const SupervisorStatusRow r{recv_ns,
                              s.seq,
                              s.publish_time_ns,
                              s.dds_publish_time_ns,
                              s.state,
                              s.safe_action,
                              s.fault_reason,
                              s.faulted_motor_id,
                              s.fault_code,
                              s.fault_time_ns,
                              s.last_heartbeat_age_ns,
                              s.commands_limited,
                              s.setpoints_vetted,
                              s.setpoints_clamped,
                              s.setpoints_rejected,
                              s.last_setpoint_clamp_motor_id,
                              s.last_setpoint_clamp_field,
                              s.last_setpoint_clamp_requested,
                              s.last_setpoint_clamp_applied};
  return line(format_row(r));
}

bool RecordWriter::write(const focrt_msg_FaultEvent& s, std::int64_t recv_ns) {
  const FaultEventRow r{recv_ns,    s.seq,        s.time_ns,      s.dds_publish_time_ns, s.source,
                        s.motor_id, s.fault_code, s.fault_reason, s.supervisor_state,    s.description};
  return line(format_row(r));
}

bool RecordWriter::write(const focrt_msg_LoopStats& s, std::int64_t recv_ns) {
  const LoopStatsRow r{recv_ns,
                       s.process,
                       s.pid,
                       s.seq,
                       s.publish_time_ns,
                       s.dds_publish_time_ns,
                       s.period_ns,
                       s.cycles,
                       s.overruns,
                       s.missed_periods,
                       s.deadline_misses,
                       s.dropped_samples,
                       s.realtime ? 1u : 0u,
                       s.wake_latency.p50_ns,
                       s.wake_latency.p99_ns,
                       s.wake_latency.max_ns,
                       s.cycle_time.p50_ns,
                       s.cycle_time.p99_ns,
                       s.cycle_time.max_ns};
  return line(format_row(r));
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
    std::string why;
    const bool known =
        std::apply([&](const auto&... t) { return (read_if_tag(t, tag, f, rec, &why) || ...); }, kTables);
    if (!known) return fail("unknown record tag '" + std::string(tag) + "'");
    if (!why.empty()) return fail(why);
  }
  if (line_no == 0) return fail("empty file");
  return rec;
}

}  // namespace focrt::telemetry
