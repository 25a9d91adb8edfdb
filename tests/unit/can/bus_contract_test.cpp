#include <time.h>

#include <chrono>
#include <vector>

#include "bus_contract.hpp"

namespace focrt::can::test {
namespace {

using namespace std::chrono_literals;

// Long enough for a frame to cross vcan inside an emulated kernel; "nothing arrives" is checked this long.
constexpr auto kArrive = 500ms;
constexpr auto kQuiet = 50ms;

Frame classic(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  Frame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

Frame fd_frame(std::uint32_t id, std::uint8_t len, bool brs) {
  Frame f;
  f.id = id;
  f.fd = true;
  f.brs = brs;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xa0 ^ (i * 7));
  return f;
}

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST_P(BusContract, FrameReachesEveryOtherEndpoint) {
  auto a = endpoint();
  auto b = endpoint();
  auto c = endpoint();
  const Frame sent = classic(0x123, {0xde, 0xad, 0xbe, 0xef});
  ASSERT_EQ(a->send(sent), Status::kOk);
  for (Bus* rx : {b.get(), c.get()}) {
    Received r;
    ASSERT_EQ(rx->receive(r, kArrive), Status::kOk);
    EXPECT_FALSE(r.is_error);
    EXPECT_FALSE(r.own);
    EXPECT_EQ(r.frame, sent);
  }
}

TEST_P(BusContract, SenderDoesNotReceiveItsOwnFrameByDefault) {
  auto a = endpoint();
  auto b = endpoint();
  ASSERT_EQ(a->send(classic(0x10, {1})), Status::kOk);
  Received r;
  ASSERT_EQ(b->receive(r, kArrive), Status::kOk);
  EXPECT_EQ(a->receive(r, kQuiet), Status::kTimeout);
}

TEST_P(BusContract, SenderReceivesItsOwnFrameWhenEnabled) {
  auto a = endpoint();
  auto b = endpoint();
  ASSERT_EQ(a->set_receive_own(true), Status::kOk);
  const Frame sent = classic(0x11, {2, 3});
  ASSERT_EQ(a->send(sent), Status::kOk);
  Received r;
  ASSERT_EQ(a->receive(r, kArrive), Status::kOk);
  EXPECT_TRUE(r.own);
  EXPECT_EQ(r.frame, sent);
}

TEST_P(BusContract, IdMaskFilterPassesOnlyMatchingIds) {
  auto tx = endpoint();
  auto rx = endpoint();
  const Filter f{0x120, 0x7f0, false, true};  // 0x120..0x12f
  ASSERT_EQ(rx->set_filters({&f, 1}), Status::kOk);
  for (std::uint32_t id : {0x11fU, 0x120U, 0x12fU, 0x130U, 0x520U})
    ASSERT_EQ(tx->send(classic(id, {0})), Status::kOk);
  std::vector<std::uint32_t> got;
  Received r;
  while (rx->receive(r, kQuiet * 4) == Status::kOk) got.push_back(r.frame.id);
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x120, 0x12f}));
}

TEST_P(BusContract, FilterWithFormatBitSeparatesExtendedFromStandard) {
  auto tx = endpoint();
  auto rx = endpoint();
  const Filter f{0x123, kMaxExtendedId, true, true};  // only the extended frame 0x00000123
  ASSERT_EQ(rx->set_filters({&f, 1}), Status::kOk);
  ASSERT_EQ(tx->send(classic(0x123, {1})), Status::kOk);
  ASSERT_EQ(tx->send(classic(0x123, {2}, true)), Status::kOk);
  Received r;
  ASSERT_EQ(rx->receive(r, kArrive), Status::kOk);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.data[0], 2);
  EXPECT_EQ(rx->receive(r, kQuiet), Status::kTimeout);
}

TEST_P(BusContract, EmptyFilterListReceivesNoDataFrames) {
  auto tx = endpoint();
  auto rx = endpoint();
  ASSERT_EQ(rx->set_filters({}), Status::kOk);
  ASSERT_EQ(tx->send(classic(0x1, {1})), Status::kOk);
  Received r;
  EXPECT_EQ(rx->receive(r, kQuiet), Status::kTimeout);
}

TEST_P(BusContract, FdFramesOfEveryFdLengthArriveIntact) {
  auto tx = endpoint();
  auto rx = endpoint();
  ASSERT_TRUE(tx->fd_enabled());
  for (std::uint8_t len : {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64}) {
    const Frame sent = fd_frame(0x8001 & kMaxStandardId, len, len % 2 == 0);
    ASSERT_EQ(tx->send(sent), Status::kOk) << int(len);
    Received r;
    ASSERT_EQ(rx->receive(r, kArrive), Status::kOk) << int(len);
    EXPECT_EQ(r.frame, sent) << int(len);
  }
}

TEST_P(BusContract, ExtendedFdFrameKeepsIdAndFlags) {
  auto tx = endpoint();
  auto rx = endpoint();
  Frame sent = fd_frame(0x1abcdef0, 64, true);
  sent.extended = true;
  ASSERT_EQ(tx->send(sent), Status::kOk);
  Received r;
  ASSERT_EQ(rx->receive(r, kArrive), Status::kOk);
  EXPECT_EQ(r.frame, sent);
  EXPECT_TRUE(r.frame.brs);
}

TEST_P(BusContract, InvalidFramesAreRejectedBeforeTheBus) {
  auto tx = endpoint();
  auto rx = endpoint();
  Frame too_long = fd_frame(0x10, 9, false);
  too_long.len = 9;
  EXPECT_EQ(tx->send(too_long), Status::kInvalidFrame);
  Frame classic_nine = classic(0x10, {});
  classic_nine.len = 9;
  EXPECT_EQ(tx->send(classic_nine), Status::kInvalidFrame);
  EXPECT_EQ(tx->send(classic(0x800, {1})), Status::kInvalidFrame);  // standard id out of range
  Frame brs_classic = classic(0x10, {1});
  brs_classic.brs = true;
  EXPECT_EQ(tx->send(brs_classic), Status::kInvalidFrame);
  Received r;
  EXPECT_EQ(rx->receive(r, kQuiet), Status::kTimeout);
}

TEST_P(BusContract, ReceiveWaitsForTheTimeoutWhenNothingIsSent) {
  auto rx = endpoint();
  Received r;
  const std::int64_t t0 = mono_ns();
  EXPECT_EQ(rx->receive(r, 30ms), Status::kTimeout);
  const std::int64_t waited = mono_ns() - t0;
  EXPECT_GE(waited, 30'000'000);
  EXPECT_LT(waited, 1'000'000'000);
}

TEST_P(BusContract, ErrorFramesAreDeliveredOnlyForSubscribedClasses) {
  auto tx = endpoint();
  auto subscribed = endpoint();
  auto unsubscribed = endpoint();
  ASSERT_EQ(subscribed->set_error_mask(error_class::kTxTimeout), Status::kOk);
  ErrorFrame e;
  e.classes = error_class::kTxTimeout;
  ASSERT_EQ(tx->send_error(e), Status::kOk);
  Received r;
  ASSERT_EQ(subscribed->receive(r, kArrive), Status::kOk);
  EXPECT_TRUE(r.is_error);
  EXPECT_EQ(r.error.classes, error_class::kTxTimeout);
  EXPECT_EQ(unsubscribed->receive(r, kQuiet), Status::kTimeout);
}

TEST_P(BusContract, BusOffErrorFrameIsReportedAndBlocksSendingUntilRestart) {
  auto controller = endpoint();
  auto node = endpoint();
  ASSERT_EQ(node->set_error_mask(error_class::kAll), Status::kOk);
  ErrorFrame off;
  off.classes = error_class::kBusOff;
  ASSERT_EQ(controller->send_error(off), Status::kOk);
  Received r;
  ASSERT_EQ(node->receive(r, kArrive), Status::kOk);
  ASSERT_TRUE(r.is_error);
  EXPECT_EQ(node->bus_state(), BusState::kBusOff);
  EXPECT_EQ(node->counters().bus_off_events, 1U);
  EXPECT_EQ(node->send(classic(0x1, {1})), Status::kBusOff);

  ErrorFrame restarted;
  restarted.classes = error_class::kRestarted;
  ASSERT_EQ(controller->send_error(restarted), Status::kOk);
  ASSERT_EQ(node->receive(r, kArrive), Status::kOk);
  EXPECT_EQ(node->bus_state(), BusState::kErrorActive);
  EXPECT_EQ(node->send(classic(0x1, {1})), Status::kOk);
}

TEST_P(BusContract, ControllerPassiveReportMakesTheStateErrorPassive) {
  auto controller = endpoint();
  auto node = endpoint();
  ASSERT_EQ(node->set_error_mask(error_class::kController), Status::kOk);
  ErrorFrame e;
  e.classes = error_class::kController;
  e.data[1] = controller_status::kTxPassive;
  ASSERT_EQ(controller->send_error(e), Status::kOk);
  Received r;
  ASSERT_EQ(node->receive(r, kArrive), Status::kOk);
  EXPECT_EQ(node->bus_state(), BusState::kErrorPassive);
}

TEST_P(BusContract, FramesFromOneSenderArriveInSendOrder) {
  auto tx = endpoint();
  auto rx = endpoint();
  constexpr int kFrames = 8;  // within the default txqueuelen of a CAN device
  for (int i = 0; i < kFrames; ++i)
    ASSERT_EQ(tx->send(classic(0x100, {static_cast<std::uint8_t>(i)})), Status::kOk);
  for (int i = 0; i < kFrames; ++i) {
    Received r;
    ASSERT_EQ(rx->receive(r, kArrive), Status::kOk);
    EXPECT_EQ(r.frame.data[0], i);
  }
  EXPECT_EQ(rx->counters().rx_frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(tx->counters().tx_frames, static_cast<std::uint64_t>(kFrames));
}

}  // namespace
}  // namespace focrt::can::test
