// The focrt telemetry record file (`focrt record FILE`): a line-oriented, comma-separated text file that a
// person can read with `less`, a spreadsheet can open, and gnuplot/awk can filter by its first column.
// Layout (specified in full in docs/telemetry.md):
//   line 1             "# focrt-record 2"   (2: SS lines carry the setpoint counters)
//   "# key value"      header lines: robot, started_realtime_ns, ...
//   "#columns TAG c…"  one per record tag, naming its columns in order
//   "TAG,v1,v2,…"      one data line per motor (MS, MC), per joint (JC) or per sample (SS, FE, LS)
// Every line starts with recv_ns, the recorder's CLOCK_MONOTONIC time when it took the sample. Doubles are
// written with 17 significant digits so they read back bit-exact. Text fields never contain ',' or
// newlines (replaced by ';' and ' '). This unit must never touch DDS entities: it only formats and parses.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "focrt_msgs.h"

namespace focrt::telemetry {

inline constexpr int kRecordFormatVersion = 2;

struct MotorStateRow {
  std::int64_t recv_ns = 0;
  std::uint64_t seq = 0;
  std::int64_t sample_time_ns = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t dds_publish_time_ns = 0;
  std::uint32_t index = 0;
  std::uint32_t id = 0;
  std::string joint_name;
  std::uint32_t mode = 0;
  std::uint32_t fault = 0;
  std::uint32_t stale = 0;
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double torque_Nm = 0.0;
  double q_current_A = 0.0;
  double d_current_A = 0.0;
  double voltage_V = 0.0;
  double motor_temp_C = 0.0;
  double board_temp_C = 0.0;
};

// What MC and JC rows share: the stream header with the entry's index, and the entry's targets.
struct CommandRowHeader {
  std::int64_t recv_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t source_seq = 0;
  std::int64_t source_sample_time_ns = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t dds_publish_time_ns = 0;
  std::uint32_t index = 0;
};

struct CommandTargets {
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double feedforward_torque_Nm = 0.0;
  double kp_scale = 0.0;
  double kd_scale = 0.0;
  double max_torque_Nm = 0.0;
};

struct MotorCommandRow : CommandRowHeader, CommandTargets {
  std::uint32_t id = 0;
  std::uint32_t mode = 0;
  std::uint32_t limited = 0;
  double q_current_A = 0.0;
  double d_current_A = 0.0;
};

struct JointCommandRow : CommandRowHeader, CommandTargets {
  std::uint32_t motor_id = 0;
  std::string joint_name;
  std::uint32_t mode = 0;
};

struct SupervisorStatusRow {
  std::int64_t recv_ns = 0;
  std::uint64_t seq = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t dds_publish_time_ns = 0;
  std::uint32_t state = 0;
  std::uint32_t safe_action = 0;
  std::uint32_t fault_reason = 0;
  std::uint32_t faulted_motor_id = 0;
  std::uint32_t fault_code = 0;
  std::int64_t fault_time_ns = 0;
  std::int64_t last_heartbeat_age_ns = 0;
  std::uint64_t commands_limited = 0;
  std::uint64_t setpoints_vetted = 0;
  std::uint64_t setpoints_clamped = 0;
  std::uint64_t setpoints_rejected = 0;
  std::uint32_t last_setpoint_clamp_motor_id = 0;
  std::uint32_t last_setpoint_clamp_field = 0;
  double last_setpoint_clamp_requested = 0.0;
  double last_setpoint_clamp_applied = 0.0;
};

struct FaultEventRow {
  std::int64_t recv_ns = 0;
  std::uint64_t seq = 0;
  std::int64_t time_ns = 0;
  std::int64_t dds_publish_time_ns = 0;
  std::uint32_t source = 0;
  std::uint32_t motor_id = 0;
  std::uint32_t fault_code = 0;
  std::uint32_t fault_reason = 0;
  std::uint32_t supervisor_state = 0;
  std::string description;
};

struct LoopStatsRow {
  std::int64_t recv_ns = 0;
  std::string process;
  std::uint32_t pid = 0;
  std::uint64_t seq = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t dds_publish_time_ns = 0;
  std::int64_t period_ns = 0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t missed_periods = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t dropped_samples = 0;
  std::uint32_t realtime = 0;
  std::int64_t wake_p50_ns = 0;
  std::int64_t wake_p99_ns = 0;
  std::int64_t wake_max_ns = 0;
  std::int64_t cycle_p50_ns = 0;
  std::int64_t cycle_p99_ns = 0;
  std::int64_t cycle_max_ns = 0;
};

struct RecordHeader {
  int version = kRecordFormatVersion;
  std::string robot;
  std::int64_t started_realtime_ns = 0;
  std::int64_t started_monotonic_ns = 0;
};

// Writes a record file. Not thread-safe; every write_* returns false once a write has failed.
class RecordWriter {
 public:
  [[nodiscard]] static std::optional<RecordWriter> open(const std::string& path, const RecordHeader& header,
                                                        std::string* error = nullptr);
  RecordWriter(RecordWriter&& other) noexcept;
  RecordWriter& operator=(RecordWriter&&) = delete;
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  ~RecordWriter();

  bool write(const focrt_msg_MotorStates& s, std::int64_t recv_ns);
  bool write(const focrt_msg_MotorCommands& s, std::int64_t recv_ns);
  bool write(const focrt_msg_JointCommands& s, std::int64_t recv_ns);
  bool write(const focrt_msg_SupervisorStatus& s, std::int64_t recv_ns);
  bool write(const focrt_msg_FaultEvent& s, std::int64_t recv_ns);
  bool write(const focrt_msg_LoopStats& s, std::int64_t recv_ns);
  bool flush();
  [[nodiscard]] std::uint64_t lines_written() const noexcept { return lines_; }

 private:
  explicit RecordWriter(std::FILE* f) noexcept : file_(f) {}
  bool line(const std::string& text);

  std::FILE* file_ = nullptr;
  bool ok_ = true;
  std::uint64_t lines_ = 0;
};

struct Recording {
  RecordHeader header;
  std::vector<MotorStateRow> motor_states;
  std::vector<MotorCommandRow> motor_commands;
  std::vector<JointCommandRow> joint_commands;
  std::vector<SupervisorStatusRow> supervisor_status;
  std::vector<FaultEventRow> faults;
  std::vector<LoopStatsRow> loop_stats;
};

// Reads a whole record file. Errors name the line number; unknown tags are an error (a newer format).
[[nodiscard]] std::optional<Recording> read_recording(const std::string& path, std::string* error = nullptr);

}  // namespace focrt::telemetry
