// The record file format: what RecordWriter writes, read_recording reads back exactly (doubles bit-exact,
// text fields sanitized), and malformed or foreign files are rejected with the line number.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "focrt/telemetry/record_file.hpp"

namespace ft = focrt::telemetry;

namespace {

std::string temp_path(const char* name) {
  return std::string("/tmp/focrt_test_record_") + std::to_string(getpid()) + "_" + name + ".csv";
}

struct TempFile {
  explicit TempFile(const char* name) : path(temp_path(name)) {}
  ~TempFile() { std::remove(path.c_str()); }
  std::string path;
};

}  // namespace

TEST(RecordFile, MotorStatesRoundTripBitExactPerMotor) {
  TempFile f("ms");
  focrt_msg_MotorState motors[2] = {};
  motors[0].id = 3;
  std::snprintf(motors[0].joint_name, sizeof motors[0].joint_name, "left,hip");  // comma must not split
  motors[0].mode = 10;
  motors[0].position_rad = 0.1 + 0.2;  // not representable in short decimal
  motors[0].velocity_rad_s = -1e-300;
  motors[0].torque_Nm = std::numeric_limits<double>::max();
  motors[0].q_current_A = 1.0 / 3.0;
  motors[1].id = 4;
  motors[1].stale = true;
  motors[1].fault = 35;
  motors[1].board_temp_C = 61.5;
  focrt_msg_MotorStates s{};
  s.seq = 123456789012345ull;
  s.sample_time_ns = -5;
  s.publish_time_ns = 9'000'000'000'000'000'000;
  s.dds_publish_time_ns = 42;
  s.motors._buffer = motors;
  s.motors._length = 2;
  s.motors._maximum = 2;
  {
    ft::RecordHeader h;
    h.robot = "quad";
    h.started_realtime_ns = 1'700'000'000'000'000'000;
    auto w = ft::RecordWriter::open(f.path, h);
    ASSERT_TRUE(w.has_value());
    ASSERT_TRUE(w->write(s, 77));
    ASSERT_TRUE(w->flush());
    EXPECT_EQ(w->lines_written(), 2u);
  }
  std::string error;
  auto rec = ft::read_recording(f.path, &error);
  ASSERT_TRUE(rec.has_value()) << error;
  EXPECT_EQ(rec->header.robot, "quad");
  EXPECT_EQ(rec->header.started_realtime_ns, 1'700'000'000'000'000'000);
  ASSERT_EQ(rec->motor_states.size(), 2u);
  const auto& r0 = rec->motor_states[0];
  EXPECT_EQ(r0.recv_ns, 77);
  EXPECT_EQ(r0.seq, 123456789012345ull);
  EXPECT_EQ(r0.sample_time_ns, -5);
  EXPECT_EQ(r0.publish_time_ns, 9'000'000'000'000'000'000);
  EXPECT_EQ(r0.dds_publish_time_ns, 42);
  EXPECT_EQ(r0.index, 0u);
  EXPECT_EQ(r0.id, 3u);
  EXPECT_EQ(r0.joint_name, "left;hip");
  EXPECT_EQ(r0.mode, 10u);
  EXPECT_EQ(r0.position_rad, 0.1 + 0.2);
  EXPECT_EQ(r0.velocity_rad_s, -1e-300);
  EXPECT_EQ(r0.torque_Nm, std::numeric_limits<double>::max());
  EXPECT_EQ(r0.q_current_A, 1.0 / 3.0);
  const auto& r1 = rec->motor_states[1];
  EXPECT_EQ(r1.index, 1u);
  EXPECT_EQ(r1.id, 4u);
  EXPECT_EQ(r1.stale, 1u);
  EXPECT_EQ(r1.fault, 35u);
  EXPECT_EQ(r1.board_temp_C, 61.5);
}

TEST(RecordFile, EveryOtherTopicRoundTrips) {
  TempFile f("all");
  focrt_msg_MotorCommand cmds[1] = {};
  cmds[0].id = 9;
  cmds[0].mode = 9;
  cmds[0].limited = true;
  cmds[0].q_current_A = 2.5;
  cmds[0].kd_scale = 0.25;
  focrt_msg_MotorCommands mc{};
  mc.seq = 11;
  mc.source_seq = 10;
  mc.source_sample_time_ns = 1000;
  mc.publish_time_ns = 1500;
  mc.motors = {1, 1, cmds, false};
  focrt_msg_JointCommand joints[1] = {};
  joints[0].motor_id = 9;
  std::snprintf(joints[0].joint_name, sizeof joints[0].joint_name, "knee");
  joints[0].mode = 2;
  joints[0].position_rad = -0.3;
  focrt_msg_JointCommands jc{};
  jc.seq = 12;
  jc.joints = {1, 1, joints, false};
  focrt_msg_SupervisorStatus ss{};
  ss.seq = 13;
  ss.state = 4;
  ss.fault_reason = 1;
  ss.faulted_motor_id = 9;
  ss.fault_code = 33;
  ss.last_heartbeat_age_ns = 900;
  ss.commands_limited = 5;
  ss.setpoints_vetted = 40;
  ss.setpoints_clamped = 7;
  ss.setpoints_rejected = 2;
  ss.last_setpoint_clamp_motor_id = 9;
  ss.last_setpoint_clamp_field = 1;
  ss.last_setpoint_clamp_requested = 3.25;
  ss.last_setpoint_clamp_applied = 2.8;
  focrt_msg_FaultEvent fe{};
  fe.seq = 2;
  fe.source = 1;
  fe.motor_id = 9;
  fe.fault_code = 33;
  std::snprintf(fe.description, sizeof fe.description, "driver, fault\nnext line");
  focrt_msg_LoopStats ls{};
  std::snprintf(ls.process, sizeof ls.process, "focrt-impedance");
  ls.pid = 4321;
  ls.overruns = 2;
  ls.realtime = true;
  ls.wake_latency.p99_ns = 55'000;
  ls.cycle_time.max_ns = 321'000;
  {
    auto w = ft::RecordWriter::open(f.path, ft::RecordHeader{});
    ASSERT_TRUE(w.has_value());
    ASSERT_TRUE(w->write(mc, 1));
    ASSERT_TRUE(w->write(jc, 2));
    ASSERT_TRUE(w->write(ss, 3));
    ASSERT_TRUE(w->write(fe, 4));
    ASSERT_TRUE(w->write(ls, 5));
  }
  std::string error;
  auto rec = ft::read_recording(f.path, &error);
  ASSERT_TRUE(rec.has_value()) << error;
  ASSERT_EQ(rec->motor_commands.size(), 1u);
  EXPECT_EQ(rec->motor_commands[0].recv_ns, 1);
  EXPECT_EQ(rec->motor_commands[0].source_seq, 10u);
  EXPECT_EQ(rec->motor_commands[0].source_sample_time_ns, 1000);
  EXPECT_EQ(rec->motor_commands[0].id, 9u);
  EXPECT_EQ(rec->motor_commands[0].limited, 1u);
  EXPECT_EQ(rec->motor_commands[0].q_current_A, 2.5);
  EXPECT_EQ(rec->motor_commands[0].kd_scale, 0.25);
  ASSERT_EQ(rec->joint_commands.size(), 1u);
  EXPECT_EQ(rec->joint_commands[0].joint_name, "knee");
  EXPECT_EQ(rec->joint_commands[0].mode, 2u);
  EXPECT_EQ(rec->joint_commands[0].position_rad, -0.3);
  ASSERT_EQ(rec->supervisor_status.size(), 1u);
  EXPECT_EQ(rec->supervisor_status[0].state, 4u);
  EXPECT_EQ(rec->supervisor_status[0].fault_code, 33u);
  EXPECT_EQ(rec->supervisor_status[0].last_heartbeat_age_ns, 900);
  EXPECT_EQ(rec->supervisor_status[0].commands_limited, 5u);
  EXPECT_EQ(rec->supervisor_status[0].setpoints_vetted, 40u);
  EXPECT_EQ(rec->supervisor_status[0].setpoints_clamped, 7u);
  EXPECT_EQ(rec->supervisor_status[0].setpoints_rejected, 2u);
  EXPECT_EQ(rec->supervisor_status[0].last_setpoint_clamp_motor_id, 9u);
  EXPECT_EQ(rec->supervisor_status[0].last_setpoint_clamp_field, 1u);
  EXPECT_EQ(rec->supervisor_status[0].last_setpoint_clamp_requested, 3.25);
  EXPECT_EQ(rec->supervisor_status[0].last_setpoint_clamp_applied, 2.8);
  ASSERT_EQ(rec->faults.size(), 1u);
  EXPECT_EQ(rec->faults[0].description, "driver; fault next line");
  EXPECT_EQ(rec->faults[0].motor_id, 9u);
  ASSERT_EQ(rec->loop_stats.size(), 1u);
  EXPECT_EQ(rec->loop_stats[0].process, "focrt-impedance");
  EXPECT_EQ(rec->loop_stats[0].pid, 4321u);
  EXPECT_EQ(rec->loop_stats[0].overruns, 2u);
  EXPECT_EQ(rec->loop_stats[0].realtime, 1u);
  EXPECT_EQ(rec->loop_stats[0].wake_p99_ns, 55'000);
  EXPECT_EQ(rec->loop_stats[0].cycle_max_ns, 321'000);
}

TEST(RecordFile, FileWithoutMagicLineIsRejected) {
  TempFile f("nomagic");
  std::ofstream(f.path) << "MS,1,2,3\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find(":1:"), std::string::npos) << error;
}

TEST(RecordFile, TruncatedLineIsRejectedWithItsLineNumber) {
  TempFile f("trunc");
  std::ofstream(f.path) << "# focrt-record 2\n# robot r\nSS,1,2,3\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find(":3:"), std::string::npos) << error;
}

TEST(RecordFile, NonNumericFieldIsRejected) {
  TempFile f("nan");
  std::ofstream(f.path) << "# focrt-record 2\nSS,1,x,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18.5,19.5\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find(":2:"), std::string::npos) << error;
}

TEST(RecordFile, UnknownTagIsRejected) {
  TempFile f("tag");
  std::ofstream(f.path) << "# focrt-record 2\nZZ,1\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find("ZZ"), std::string::npos) << error;
}

TEST(RecordFile, NewerFormatVersionIsRejected) {
  TempFile f("ver");
  std::ofstream(f.path) << "# focrt-record 3\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find("version 3"), std::string::npos) << error;
}

TEST(RecordFile, VersionOneFileWithoutTheSetpointColumnsIsRejected) {
  TempFile f("v1");
  std::ofstream(f.path) << "# focrt-record 1\nSS,1,2,3,4,5,6,7,8,9,10,11,12\n";
  std::string error;
  EXPECT_FALSE(ft::read_recording(f.path, &error).has_value());
  EXPECT_NE(error.find("version 1"), std::string::npos) << error;
}

// The file read as plain text, without read_recording: every data line has as many fields as its tag's
// #columns line names, and a value set in the message stands in the column of its name (awk and
// spreadsheet users find columns by these names).
TEST(RecordFile, ColumnsLinesNameTheFieldsOfEveryDataLine) {
  TempFile f("columns");
  focrt_msg_MotorState motors[1] = {};
  motors[0].id = 7;
  motors[0].fault = 35;
  motors[0].board_temp_C = 61.5;
  focrt_msg_MotorStates ms{};
  ms.seq = 99;
  ms.motors = {1, 1, motors, false};
  focrt_msg_LoopStats ls{};
  std::snprintf(ls.process, sizeof ls.process, "focrt-supervisor");
  ls.deadline_misses = 4;
  ls.cycle_time.p99_ns = 12'345;
  {
    auto w = ft::RecordWriter::open(f.path, ft::RecordHeader{});
    ASSERT_TRUE(w.has_value());
    ASSERT_TRUE(w->write(ms, 1000));
    ASSERT_TRUE(w->write(ls, 2000));
  }
  auto split = [](const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (const char c : s) {
      if (c == sep) {
        out.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    out.push_back(cur);
    return out;
  };
  std::map<std::string, std::vector<std::string>> columns;  // tag -> names
  std::map<std::string, std::vector<std::string>> data;     // tag -> fields of its one line
  std::ifstream in(f.path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#columns ", 0) == 0) {
      auto names = split(line.substr(9), ' ');
      const std::string tag = names.front();
      names.erase(names.begin());
      columns[tag] = names;
    } else if (!line.empty() && line[0] != '#') {
      auto fields = split(line, ',');
      const std::string tag = fields.front();
      fields.erase(fields.begin());
      data[tag] = fields;
    }
  }
  for (const char* tag : {"MS", "MC", "JC", "SS", "FE", "LS"}) {
    ASSERT_EQ(columns.count(tag), 1u) << tag;
    EXPECT_EQ(columns[tag].front(), "recv_ns") << tag;
  }
  auto value = [&](const std::string& tag, const std::string& name) -> std::string {
    const auto& names = columns[tag];
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == name) return k < data[tag].size() ? data[tag][k] : "<missing>";
    }
    return "<no column " + name + ">";
  };
  ASSERT_EQ(data["MS"].size(), columns["MS"].size());
  ASSERT_EQ(data["LS"].size(), columns["LS"].size());
  EXPECT_EQ(value("MS", "recv_ns"), "1000");
  EXPECT_EQ(value("MS", "seq"), "99");
  EXPECT_EQ(value("MS", "id"), "7");
  EXPECT_EQ(value("MS", "fault"), "35");
  EXPECT_EQ(value("MS", "board_temp_C"), "61.5");
  EXPECT_EQ(value("LS", "recv_ns"), "2000");
  EXPECT_EQ(value("LS", "process"), "focrt-supervisor");
  EXPECT_EQ(value("LS", "deadline_misses"), "4");
  EXPECT_EQ(value("LS", "cycle_p99_ns"), "12345");
}

// The layout against its specification, docs/telemetry.md's table of tags and fields: each #columns line
// names recv_ns and then exactly the fields the table lists for that tag, in that order.
TEST(RecordFile, ColumnsAreTheDocumentedFields) {
  std::ifstream doc(std::string(FOCRT_DOCS_DIR) + "/telemetry.md");
  ASSERT_TRUE(doc) << "docs/telemetry.md is missing";
  std::map<std::string, std::string> documented;  // tag -> "recv_ns f1 f2 ..."
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("| `", 0) != 0 || line.size() < 7 || line[5] != '`' || !std::isupper(line[3])) continue;
    const std::string tag = line.substr(3, 2);
    const std::size_t last = line.rfind(" |");
    const std::size_t before = line.rfind("| ", last - 1);
    if (last == std::string::npos || before == std::string::npos) continue;
    documented[tag] = "recv_ns " + line.substr(before + 2, last - before - 2);
  }
  TempFile f("documented");
  { ASSERT_TRUE(ft::RecordWriter::open(f.path, ft::RecordHeader{}).has_value()); }
  std::ifstream in(f.path);
  std::size_t tags = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#columns ", 0) != 0) continue;
    const std::string tag = line.substr(9, 2);
    ASSERT_EQ(documented.count(tag), 1u) << tag << " is not in docs/telemetry.md's table";
    EXPECT_EQ(line.substr(12), documented[tag]) << tag;
    ++tags;
  }
  EXPECT_EQ(tags, 6u);
  EXPECT_EQ(documented.size(), 6u);
}
