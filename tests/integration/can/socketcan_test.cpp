// SocketCAN backend against a real kernel: the shared bus contract (tests/unit/can/bus_contract_test.cpp)
// plus what only a kernel can show (MTU checks, a missing interface, kernel receive-queue drops, candump
// interoperability). Built as one static executable so it runs inside a bare initramfs under QEMU
// (qemu/run_socketcan_qemu.sh), or natively where the host kernel has PF_CAN and vcan.
#include <fcntl.h>
#include <linux/netlink.h>
#include <linux/pkt_sched.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <signal.h>
#include <sys/socket.h>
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

// An emulated SJA1000 controller (QEMU kvaser_pci on a QEMU CAN bus; classic CAN only): the real driver
// path with a transmit queue of txqueuelen 10 in front of a one-frame hardware buffer, so ENOBUFS happens.
class SocketCanController : public ::testing::Test {
 protected:
  void SetUp() override {
    if (if_nametoindex("can0") == 0 || if_nametoindex("can1") == 0) {
      GTEST_SKIP() << "no CAN controllers can0/can1 (QEMU runs this with two kvaser_pci devices)";
    }
    ASSERT_EQ(SocketCan::configure_controller("can0", 1'000'000, 0, 100), "");
    ASSERT_EQ(SocketCan::configure_controller("can1", 1'000'000, 0, 100), "");
  }
  static std::unique_ptr<SocketCan> open(const char* name, int retries) {
    SocketCanConfig c;
    c.interface = name;
    c.fd = false;
    c.enobufs_retries = retries;
    c.enobufs_wait_ns = 500'000;
    auto r = SocketCan::open(c);
    EXPECT_NE(r.bus, nullptr) << r.error;
    return std::move(r.bus);
  }
};

Frame eight_bytes(std::uint32_t id, int n) {
  Frame f;
  f.id = id;
  f.len = 8;
  f.data.fill(static_cast<std::uint8_t>(n));
  return f;
}

TEST_F(SocketCanController, FramesCrossTheBusBetweenTwoControllers) {
  auto tx = open("can0", 5);
  auto rx = open("can1", 5);
  ASSERT_EQ(tx->send(eight_bytes(0x321, 9)), Status::kOk);
  Received r;
  ASSERT_EQ(rx->receive(r, 1s), Status::kOk);
  EXPECT_EQ(r.frame, eight_bytes(0x321, 9));
}

// A root pfifo qdisc with limit 0 cannot queue anything and, unlike a non-empty limit, cannot be bypassed:
// every frame written to the interface fails with ENOBUFS, exactly what a full device queue returns.
std::string attach_zero_length_fifo(const char* ifname) {
  struct {
    nlmsghdr hdr;
    tcmsg tc;
    char attrs[64];
  } req{};
  req.hdr.nlmsg_len = NLMSG_LENGTH(sizeof(tcmsg));
  req.hdr.nlmsg_type = RTM_NEWQDISC;
  req.hdr.nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK | NLM_F_CREATE | NLM_F_REPLACE;
  req.tc.tcm_family = AF_UNSPEC;
  req.tc.tcm_ifindex = static_cast<int>(if_nametoindex(ifname));
  req.tc.tcm_handle = 0x10000;
  req.tc.tcm_parent = TC_H_ROOT;
  const auto add = [&](std::uint16_t type, const void* data, std::size_t len) {
    auto* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(&req) + NLMSG_ALIGN(req.hdr.nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<std::uint16_t>(RTA_LENGTH(len));
    std::memcpy(RTA_DATA(a), data, len);
    req.hdr.nlmsg_len = NLMSG_ALIGN(req.hdr.nlmsg_len) + RTA_ALIGN(a->rta_len);
  };
  add(TCA_KIND, "pfifo", 6);
  const tc_fifo_qopt opt{0};
  add(TCA_OPTIONS, &opt, sizeof(opt));
  const int sock = socket(AF_NETLINK, SOCK_RAW, NETLINK_ROUTE);
  if (sock < 0) return std::strerror(errno);
  sockaddr_nl addr{};
  addr.nl_family = AF_NETLINK;
  std::string result;
  if (sendto(sock, &req, req.hdr.nlmsg_len, 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    result = std::strerror(errno);
  } else {
    alignas(nlmsghdr) char reply[512];
    const ssize_t n = recv(sock, reply, sizeof(reply), 0);
    const auto* h = reinterpret_cast<const nlmsghdr*>(reply);
    if (n < 0) {
      result = std::strerror(errno);
    } else if (h->nlmsg_type == NLMSG_ERROR && static_cast<const nlmsgerr*>(NLMSG_DATA(h))->error != 0) {
      result = std::strerror(-static_cast<const nlmsgerr*>(NLMSG_DATA(h))->error);
    }
  }
  close(sock);
  return result;
}

class SocketCanFullQueue : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SocketCan::create_vcan("vcanfull"), "");
    ASSERT_EQ(attach_zero_length_fifo("vcanfull"), "");
  }
  static std::unique_ptr<SocketCan> open(int retries, std::int64_t wait_ns) {
    SocketCanConfig c;
    c.interface = "vcanfull";
    c.enobufs_retries = retries;
    c.enobufs_wait_ns = wait_ns;
    auto r = SocketCan::open(c);
    EXPECT_NE(r.bus, nullptr) << r.error;
    return std::move(r.bus);
  }
};

TEST_F(SocketCanFullQueue, WithoutRetriesTheSendFailsAtOnceAndIsCounted) {
  auto tx = open(0, 1'000'000);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(tx->send(eight_bytes(0x100, i)), Status::kBufferFull);
  const BusCounters c = tx->counters();
  EXPECT_EQ(c.tx_buffer_full, 5U);
  EXPECT_EQ(c.tx_dropped, 5U);
  EXPECT_EQ(c.tx_retries, 0U);
  EXPECT_EQ(c.tx_frames, 0U);
}

TEST_F(SocketCanFullQueue, RetriesAreBoundedInNumberAndTime) {
  constexpr int kRetries = 4;
  constexpr std::int64_t kWaitNs = 2'000'000;
  auto tx = open(kRetries, kWaitNs);
  timespec t0{};
  timespec t1{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  EXPECT_EQ(tx->send(eight_bytes(0x100, 1)), Status::kBufferFull);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  const std::int64_t elapsed = (t1.tv_sec - t0.tv_sec) * 1'000'000'000LL + (t1.tv_nsec - t0.tv_nsec);
  const BusCounters c = tx->counters();
  EXPECT_EQ(c.tx_retries, static_cast<std::uint64_t>(kRetries));
  EXPECT_EQ(c.tx_buffer_full, 1U);
  EXPECT_EQ(c.tx_dropped, 1U);
  EXPECT_GE(elapsed, kRetries * kWaitNs);       // it really waited between tries ...
  EXPECT_LT(elapsed, 20 * kRetries * kWaitNs);  // ... and gave up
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
