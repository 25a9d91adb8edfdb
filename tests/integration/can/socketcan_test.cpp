// SocketCAN backend against a real kernel: the shared bus contract (tests/unit/can/bus_contract_tests.cpp)
// plus what only a kernel can show (MTU checks, a missing interface, kernel receive-queue drops, candump
// interoperability). Built as one static executable so it runs inside a bare initramfs under QEMU
// (qemu/run_socketcan_qemu.sh), or natively where the host kernel has PF_CAN and vcan.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "bus_contract.hpp"
#include "focrt/can/candump.hpp"
#include "focrt/can/socket_can.hpp"

namespace focrt::can::test {
namespace {

using namespace std::chrono_literals;

const char* interface_name() {
  const char* env = std::getenv("FOCRT_VCAN");
  return env != nullptr ? env : "vcan0";
}

class SocketCanBackend final : public BusBackend {
 public:
  const char* name() const override { return "SocketCan"; }
  void set_up() override {}
  void tear_down() override {}
  std::unique_ptr<Bus> endpoint() override {
    SocketCanConfig c;
    c.interface = interface_name();
    auto r = SocketCan::open(c);
    EXPECT_NE(r.bus, nullptr) << r.error;
    return std::move(r.bus);
  }
};

SocketCanBackend g_backend;
INSTANTIATE_TEST_SUITE_P(SocketCan, BusContract, ::testing::Values(&g_backend),
                         [](const auto&) { return std::string("SocketCan"); });

std::unique_ptr<SocketCan> open_vcan() {
  SocketCanConfig c;
  c.interface = interface_name();
  auto r = SocketCan::open(c);
  EXPECT_NE(r.bus, nullptr) << r.error;
  return std::move(r.bus);
}

TEST(SocketCan, MissingInterfaceIsReportedWithTheFix) {
  SocketCanConfig c;
  c.interface = "can7";
  auto r = SocketCan::open(c);
  EXPECT_EQ(r.bus, nullptr);
  EXPECT_NE(r.error.find("CAN interface 'can7' not found"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("ip link add dev can7 type vcan"), std::string::npos) << r.error;
}

TEST(SocketCan, ClassicMtuInterfaceRefusesFdWithTheFix) {
  ASSERT_EQ(SocketCan::create_vcan("vcan16", 16), "");
  SocketCanConfig c;
  c.interface = "vcan16";
  auto fd = SocketCan::open(c);
  EXPECT_EQ(fd.bus, nullptr);
  EXPECT_NE(fd.error.find("MTU 16"), std::string::npos) << fd.error;
}

TEST(SocketCan, ClassicModeRefusesFdFrames) {
  ASSERT_EQ(SocketCan::create_vcan("vcan16", 16), "");
  SocketCanConfig c;
  c.interface = "vcan16";
  c.fd = false;
  auto classic = SocketCan::open(c);
  ASSERT_NE(classic.bus, nullptr) << classic.error;
  EXPECT_FALSE(classic.bus->fd_enabled());
  Frame f;
  f.fd = true;
  f.len = 12;
  EXPECT_EQ(classic.bus->send(f), Status::kFdDisabled);
}

TEST(SocketCan, KernelReceiveQueueDropsAreCounted) {
  auto tx = open_vcan();
  auto rx = open_vcan();
  ASSERT_EQ(rx->set_receive_buffer_bytes(1), Status::kOk);  // the kernel rounds up to its minimum
  constexpr int kSent = 400;
  Frame f;
  f.id = 0x42;
  f.fd = true;
  f.len = 64;
  int sent = 0;
  for (int i = 0; i < kSent; ++i) {
    f.data[0] = static_cast<std::uint8_t>(i);
    if (tx->send(f) == Status::kOk) ++sent;
  }
  std::this_thread::sleep_for(50ms);
  Received r;
  std::uint64_t received = 0;
  while (rx->receive(r, 20ms) == Status::kOk) ++received;
  // The kernel stamps its drop counter onto the next frame it queues: one more frame carries the count.
  ASSERT_EQ(tx->send(f), Status::kOk);
  ASSERT_EQ(rx->receive(r, 500ms), Status::kOk);
  ++received;
  const BusCounters c = rx->counters();
  EXPECT_GT(c.rx_overflow, 0U);
  EXPECT_EQ(received + c.rx_overflow, static_cast<std::uint64_t>(sent) + 1);
}

// candump (can-utils) records what focrt sends; focrt's reader must parse candump's own log into exactly the
// frames that were sent, FD flags included.
TEST(SocketCan, CandumpLogOfFocrtFramesReadsBackIdentically) {
  const char* candump = "/bin/candump";
  struct stat st {};
  if (stat(candump, &st) != 0) GTEST_SKIP() << "can-utils candump not in this image";
  const std::string log = "/tmp/candump-focrt.log";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    execl(candump, "candump", "-L", interface_name(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(300ms);  // candump binds its socket
  auto tx = open_vcan();
  std::vector<Frame> sent;
  for (int i = 0; i < 12; ++i) {
    Frame f;
    f.extended = (i % 3) == 0;
    f.id = f.extended ? 0x1234500U + static_cast<std::uint32_t>(i) : 0x100U + static_cast<std::uint32_t>(i);
    f.fd = (i % 2) == 0;
    f.brs = f.fd && (i % 4) == 0;
    f.len = f.fd ? dlc_to_length(static_cast<std::uint8_t>(i + 3)) : static_cast<std::uint8_t>(i % 9);
    for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(i * 16 + k);
    ASSERT_EQ(tx->send(f), Status::kOk);
    sent.push_back(f);
  }
  std::this_thread::sleep_for(300ms);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  std::printf("candump wrote:\n%s", text.str().c_str());
  const LogParse p = parse_log(text.str());
  ASSERT_FALSE(p.error.has_value()) << p.error->message << " at line " << p.error->line;
  ASSERT_EQ(p.records.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(p.records[i].interface, interface_name());
    EXPECT_EQ(p.records[i].frame, sent[i]) << format_log_line(p.records[i]);
  }
}

}  // namespace
}  // namespace focrt::can::test

// --probe: exit 0 when this kernel can run the test natively (PF_CAN raw sockets and the test interface,
// created here if missing), 1 otherwise.
int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--probe") == 0) {
    if (!focrt::can::SocketCan::kernel_supports_can()) return 1;
    const std::string err = focrt::can::SocketCan::create_vcan(focrt::can::test::interface_name());
    if (!err.empty()) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    return 0;
  }
  ::testing::InitGoogleTest(&argc, argv);
  if (!focrt::can::SocketCan::kernel_supports_can()) {
    std::fprintf(stderr, "no PF_CAN in this kernel: run under qemu/run_socketcan_qemu.sh\n");
    return 2;
  }
  return RUN_ALL_TESTS();
}
