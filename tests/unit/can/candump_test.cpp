#include "focrt/can/candump.hpp"

#include <gtest/gtest.h>

#include <random>

#include "random_frame.hpp"

namespace focrt::can {
namespace {

LogRecord fd_record() {
  LogRecord r;
  r.time_us = 1'700'000'000'123'456;
  r.interface = "can0";
  r.frame.id = 0x8001;
  r.frame.extended = true;
  r.frame.fd = true;
  r.frame.brs = true;
  r.frame.len = 4;
  r.frame.data[0] = 0xde;
  r.frame.data[1] = 0xad;
  r.frame.data[2] = 0xbe;
  r.frame.data[3] = 0xef;
  return r;
}

TEST(Candump, ClassicFrameIsWrittenAsCandumpDoes) {
  LogRecord r;
  r.time_us = 1'700'000'000'123'456;
  r.interface = "can0";
  r.frame.id = 0x123;
  r.frame.len = 4;
  r.frame.data = {0xde, 0xad, 0xbe, 0xef};
  EXPECT_EQ(format_log_line(r), "(1700000000.123456) can0 123#DEADBEEF");
}

TEST(Candump, FdFrameCarriesTheFlagsNibbleAfterTwoHashes) {
  EXPECT_EQ(format_log_line(fd_record()), "(1700000000.123456) can0 00008001##1DEADBEEF");
}

TEST(Candump, ErrorFrameIsWrittenWithTheErrorFlagInTheId) {
  LogRecord r;
  r.time_us = 5;
  r.interface = "vcan0";
  r.is_error = true;
  r.error.classes = error_class::kBusOff;
  EXPECT_EQ(format_log_line(r), "(0000000000.000005) vcan0 20000040#0000000000000000");
}

TEST(Candump, RandomRecordsRoundTrip) {
  std::mt19937 rng(3);
  std::vector<LogRecord> records;
  for (int i = 0; i < 500; ++i) {
    LogRecord r;
    r.time_us = static_cast<std::int64_t>(rng()) * 1000 + (rng() % 1000);
    r.interface = (i % 2) != 0 ? "can0" : "vcan12";
    if (i % 17 == 0) {
      r.is_error = true;
      r.error.classes = rng() & error_class::kAll;
      for (auto& b : r.error.data) b = static_cast<std::uint8_t>(rng());
    } else {
      r.frame = test::random_frame(rng, /*with_esi=*/true);
    }
    records.push_back(r);
  }
  const LogParse back = parse_log(format_log(records));
  ASSERT_FALSE(back.error.has_value()) << back.error->message;
  ASSERT_EQ(back.records.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(back.records[i].time_us, records[i].time_us);
    EXPECT_EQ(back.records[i].interface, records[i].interface);
    EXPECT_EQ(back.records[i].is_error, records[i].is_error);
    if (records[i].is_error) {
      EXPECT_EQ(back.records[i].error, records[i].error);
    } else {
      EXPECT_EQ(back.records[i].frame, records[i].frame) << format_log_line(records[i]);
    }
  }
}

TEST(Candump, ReadsLowercaseHexAndTheEsiFlag) {
  const auto r = parse_log_line("(1.000001) can1 7ff##3aabb", 1, nullptr);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->frame.id, 0x7ffU);
  EXPECT_TRUE(r->frame.brs);
  EXPECT_TRUE(r->frame.esi);
  EXPECT_EQ(r->frame.len, 2);
  EXPECT_EQ(r->frame.data[1], 0xbb);
}

struct Malformed {
  const char* line;
  const char* field;
};

class CandumpMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(CandumpMalformed, LineIsRejectedNamingTheField) {
  const std::string text =
      std::string("(1.000000) can0 123#00\n\n") + GetParam().line + "\n(2.000000) can0 1#\n";
  const LogParse p = parse_log(text);
  ASSERT_TRUE(p.error.has_value()) << GetParam().line;
  EXPECT_EQ(p.error->line, 3U);
  EXPECT_EQ(p.error->field, GetParam().field) << p.error->message;
  EXPECT_EQ(p.records.size(), 1U);
}

INSTANTIATE_TEST_SUITE_P(
    Lines, CandumpMalformed,
    ::testing::Values(
        Malformed{"1.000000) can0 123#00", "timestamp"}, Malformed{"(1.00000) can0 123#00", "timestamp"},
        Malformed{"(1.0000x0) can0 123#00", "timestamp"}, Malformed{"(1.000000)can0 123#00", "interface"},
        Malformed{"(1.000000) can0", "interface"}, Malformed{"(1.000000) can0 12#00", "id"},
        Malformed{"(1.000000) can0 12G#00", "id"}, Malformed{"(1.000000) can0 800#00", "id"},
        Malformed{"(1.000000) can0 1234", "separator"}, Malformed{"(1.000000) can0 123##", "flags"},
        Malformed{"(1.000000) can0 123##X00", "flags"}, Malformed{"(1.000000) can0 123#0", "data"},
        Malformed{"(1.000000) can0 123#001122334455667788", "data"},
        Malformed{"(1.000000) can0 123##0001122334455667788", "data"},
        Malformed{"(1.000000) can0 123#R", "data"}, Malformed{"(1.000000) can0 123#zz", "data"},
        Malformed{"(1.000000) can0 123#00 extra", "data"}, Malformed{"(1.000000) can0 20000040#00", "data"}));

}  // namespace
}  // namespace focrt::can
