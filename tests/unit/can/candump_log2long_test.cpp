// Interoperability with can-utils: a log written by focrt is read by can-utils' own parser (log2long, which
// runs parse_canframe() from can-utils' lib.c on every line) and by focrt's reader; both must see the same
// frames. log2long prints each frame in candump's long form: "(ts)  iface  ID  [len]  B0 B1 ...", with a
// two-digit length for CAN-FD frames.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "focrt/can/candump.hpp"
#include "random_frame.hpp"

namespace focrt::can {
namespace {

struct LongLine {
  std::string timestamp;
  std::string interface;
  std::string id;
  std::string len;  // as printed, brackets stripped
  std::vector<std::string> bytes;
};

std::vector<LongLine> run_log2long(const std::string& path) {
  std::vector<LongLine> out;
  const std::string cmd = "log2long < " + path;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[1024];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) {
    std::istringstream in(buf);
    LongLine l;
    std::string len;
    in >> l.timestamp >> l.interface >> l.id >> len;
    if (len.size() < 3) continue;
    l.len = len.substr(1, len.size() - 2);
    const int n = std::stoi(l.len);
    for (int i = 0; i < n; ++i) {
      std::string b;
      in >> b;
      l.bytes.push_back(b);
    }
    out.push_back(l);
  }
  EXPECT_EQ(pclose(p), 0) << "log2long failed (Debian package can-utils)";
  return out;
}

std::string hex(std::uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof(b), "%0*X", digits, v);
  return b;
}

TEST(CandumpInterop, Log2longReadsFocrtLogsAsFocrtsReaderDoes) {
  std::mt19937 rng(5);
  std::vector<LogRecord> records;
  for (int i = 0; i < 200; ++i) {
    LogRecord r;
    r.time_us = 1'700'000'000'000'000 + static_cast<std::int64_t>(i) * 1001;
    r.interface = i % 3 == 0 ? "vcan0" : "can1";
    if (i % 25 == 0) {
      r.is_error = true;
      r.error.classes = error_class::kBusOff | error_class::kController;
      r.error.data[1] = controller_status::kTxPassive;
    } else {
      r.frame = test::random_frame(rng, /*with_esi=*/false);
    }
    records.push_back(r);
  }
  const std::string path = "/tmp/focrt-candump-" + std::to_string(getpid()) + ".log";
  {
    std::ofstream out(path);
    out << format_log(records);
  }
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const LogParse ours = parse_log(text);
  const std::vector<LongLine> theirs = run_log2long(path);
  std::remove(path.c_str());
  ASSERT_FALSE(ours.error.has_value());
  ASSERT_EQ(ours.records.size(), records.size());
  ASSERT_EQ(theirs.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const LogRecord& r = ours.records[i];
    const LongLine& l = theirs[i];
    char ts[40];
    std::snprintf(ts, sizeof(ts), "(%010lld.%06lld)", static_cast<long long>(r.time_us / 1'000'000),
                  static_cast<long long>(r.time_us % 1'000'000));
    EXPECT_EQ(l.timestamp, ts);
    EXPECT_EQ(l.interface, r.interface);
    if (r.is_error) {
      EXPECT_EQ(l.id, hex(0x20000000 | r.error.classes, 8));
      ASSERT_EQ(l.bytes.size(), 8U);
      for (int k = 0; k < 8; ++k) EXPECT_EQ(l.bytes[k], hex(r.error.data[k], 2));
      continue;
    }
    EXPECT_EQ(l.id, hex(r.frame.id, r.frame.extended ? 8 : 3)) << i;
    // can-utils prints the length of an FD frame with two digits, of a classic frame with one.
    const std::string len = std::to_string(r.frame.len);
    EXPECT_EQ(l.len, r.frame.fd && r.frame.len < 10 ? "0" + len : len) << i;
    ASSERT_EQ(l.bytes.size(), r.frame.len) << i;
    for (int k = 0; k < r.frame.len; ++k) EXPECT_EQ(l.bytes[k], hex(r.frame.data[k], 2)) << i;
  }
}

}  // namespace
}  // namespace focrt::can
