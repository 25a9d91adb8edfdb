#include "focrt/can/socket_can.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

namespace focrt::can {
namespace {

static_assert(error_class::kTxTimeout == CAN_ERR_TX_TIMEOUT && error_class::kBusOff == CAN_ERR_BUSOFF &&
              error_class::kController == CAN_ERR_CRTL && error_class::kRestarted == CAN_ERR_RESTARTED &&
              error_class::kCounters == CAN_ERR_CNT);
static_assert(controller_status::kRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              controller_status::kTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              controller_status::kActive == CAN_ERR_CRTL_ACTIVE);

// Error classes the backend always subscribes to, whatever the user's mask, to keep bus_state() true.
constexpr std::uint32_t kStateClasses =
    error_class::kBusOff | error_class::kController | error_class::kRestarted;

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string errno_text(int e) {
  return std::strerror(e);
}

int poll_ms(std::int64_t ns) {
  if (ns <= 0) return 0;
  return static_cast<int>(std::min<std::int64_t>((ns + 999'999) / 1'000'000, 1'000'000));
}

// rtnetlink request: one message with nested attributes, answered by an ACK.
struct NetlinkRequest {
  alignas(NLMSG_ALIGNTO) char buf[512]{};
  nlmsghdr* hdr = reinterpret_cast<nlmsghdr*>(buf);

  NetlinkRequest(std::uint16_t type, std::uint16_t flags) {
    hdr->nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
    hdr->nlmsg_type = type;
    hdr->nlmsg_flags = static_cast<std::uint16_t>(NLM_F_REQUEST | NLM_F_ACK | flags);
    hdr->nlmsg_seq = 1;
  }
  ifinfomsg* info() { return static_cast<ifinfomsg*>(NLMSG_DATA(hdr)); }
  rtattr* add(std::uint16_t type, const void* data, std::size_t len) {
    auto* a = reinterpret_cast<rtattr*>(buf + NLMSG_ALIGN(hdr->nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<std::uint16_t>(RTA_LENGTH(len));
    if (len != 0) std::memcpy(RTA_DATA(a), data, len);
    hdr->nlmsg_len = NLMSG_ALIGN(hdr->nlmsg_len) + RTA_ALIGN(a->rta_len);
    return a;
  }
  void end_nest(rtattr* nest) {
    nest->rta_len = static_cast<std::uint16_t>(buf + hdr->nlmsg_len - reinterpret_cast<char*>(nest));
  }
};

// 0 on success, else the kernel's errno.
int netlink_transact(NetlinkRequest& req) {
  const int sock = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (sock < 0) return errno;
  sockaddr_nl addr{};
  addr.nl_family = AF_NETLINK;
  int result = 0;
  if (sendto(sock, req.buf, req.hdr->nlmsg_len, 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    result = errno;
  } else {
    alignas(NLMSG_ALIGNTO) char reply[1024];
    const ssize_t n = recv(sock, reply, sizeof(reply), 0);
    if (n < 0) {
      result = errno;
    } else {
      const auto* h = reinterpret_cast<const nlmsghdr*>(reply);
      if (NLMSG_OK(h, static_cast<unsigned>(n)) && h->nlmsg_type == NLMSG_ERROR) {
        result = -static_cast<const nlmsgerr*>(NLMSG_DATA(h))->error;
      }
    }
  }
  close(sock);
  return result;
}

// Brings interface `index` up or down (RTM_NEWLINK changing IFF_UP alone); 0 or the kernel's errno.
int set_link_up(unsigned index, bool up) {
  NetlinkRequest req(RTM_NEWLINK, 0);
  req.info()->ifi_family = AF_UNSPEC;
  req.info()->ifi_index = static_cast<int>(index);
  req.info()->ifi_flags = up ? static_cast<unsigned>(IFF_UP) : 0u;
  req.info()->ifi_change = IFF_UP;
  return netlink_transact(req);
}

}  // namespace

bool SocketCan::kernel_supports_can() {
  const int s = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) return false;
  close(s);
  return true;
}

std::string SocketCan::create_vcan(const std::string& name, std::uint32_t mtu) {
  if (name.size() >= IFNAMSIZ) return "interface name too long: " + name;
  {
    NetlinkRequest req(RTM_NEWLINK, NLM_F_CREATE | NLM_F_EXCL);
    req.info()->ifi_family = AF_UNSPEC;
    req.add(IFLA_IFNAME, name.c_str(), name.size() + 1);
    req.add(IFLA_MTU, &mtu, sizeof(mtu));
    rtattr* linkinfo = req.add(IFLA_LINKINFO, nullptr, 0);
    req.add(IFLA_INFO_KIND, "vcan", 4);
    req.end_nest(linkinfo);
    const int e = netlink_transact(req);
    if (e != 0 && e != EEXIST) return "creating vcan '" + name + "' failed: " + errno_text(e);
  }
  const unsigned index = if_nametoindex(name.c_str());
  if (index == 0) return "vcan '" + name + "' missing after creation: " + errno_text(errno);
  const int e = set_link_up(index, true);
  if (e != 0) return "setting vcan '" + name + "' up failed: " + errno_text(e);
  return {};
}

std::string SocketCan::configure_controller(const std::string& name, std::uint32_t nominal_bps,
                                            std::uint32_t data_bps, std::uint32_t restart_ms) {
  const unsigned index = if_nametoindex(name.c_str());
  if (index == 0) return "CAN interface '" + name + "' not found: " + errno_text(errno);
  {
    // The bit timing can only change while the interface is down.
    const int e = set_link_up(index, false);
    if (e != 0) return "setting '" + name + "' down failed: " + errno_text(e);
  }
  NetlinkRequest req(RTM_NEWLINK, 0);
  req.info()->ifi_family = AF_UNSPEC;
  req.info()->ifi_index = static_cast<int>(index);
  rtattr* linkinfo = req.add(IFLA_LINKINFO, nullptr, 0);
  req.add(IFLA_INFO_KIND, "can", 3);
  rtattr* data = req.add(IFLA_INFO_DATA, nullptr, 0);
  can_bittiming bt{};
  bt.bitrate = nominal_bps;  // the kernel computes the segments (CONFIG_CAN_CALC_BITTIMING)
  req.add(IFLA_CAN_BITTIMING, &bt, sizeof(bt));
  if (data_bps != 0) {
    can_bittiming dbt{};
    dbt.bitrate = data_bps;
    req.add(IFLA_CAN_DATA_BITTIMING, &dbt, sizeof(dbt));
    can_ctrlmode cm{};
    cm.mask = CAN_CTRLMODE_FD;
    cm.flags = CAN_CTRLMODE_FD;
    req.add(IFLA_CAN_CTRLMODE, &cm, sizeof(cm));
  }
  req.add(IFLA_CAN_RESTART_MS, &restart_ms, sizeof(restart_ms));
  req.end_nest(data);
  req.end_nest(linkinfo);
  int e = netlink_transact(req);
  if (e != 0) return "configuring bit timing of '" + name + "' failed: " + errno_text(e);
  e = set_link_up(index, true);
  if (e != 0) return "setting '" + name + "' up failed: " + errno_text(e);
  return {};
}

SocketCanOpen SocketCan::open(const SocketCanConfig& config) {
  const std::string& name = config.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) return {nullptr, "invalid CAN interface name '" + name + "'"};
  const int s = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (s < 0) {
    return {nullptr, "CAN raw socket unavailable: " + errno_text(errno) +
                         " (this kernel has no PF_CAN: load the can and can-raw modules, or run on a kernel "
                         "with CONFIG_CAN_RAW)"};
  }
  const auto fail = [s](std::string msg) {
    close(s);
    return SocketCanOpen{nullptr, std::move(msg)};
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    return fail("CAN interface '" + name + "' not found: " + errno_text(errno) +
                "; create it with `ip link add dev " + name + " type vcan && ip link set " + name +
                " mtu 72 up` (virtual bus) or bring the adapter up with `ip link set " + name +
                " up type can bitrate 1000000 dbitrate 5000000 fd on`");
  }
  const int index = ifr.ifr_ifindex;
  if (ioctl(s, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    return fail("CAN interface '" + name + "' is down; bring it up with `ip link set " + name + " up`");
  }
  bool fd = false;
  if (config.fd) {
    if (ioctl(s, SIOCGIFMTU, &ifr) < 0) return fail("SIOCGIFMTU on '" + name + "': " + errno_text(errno));
    if (ifr.ifr_mtu != CANFD_MTU) {
      return fail("CAN interface '" + name + "' has MTU " + std::to_string(ifr.ifr_mtu) +
                  ", CAN-FD needs 72: `ip link set " + name + " down && ip link set " + name +
                  " mtu 72 up` (vcan) or `... type can fd on` (hardware)");
    }
    const int on = 1;
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) < 0) {
      return fail("CAN_RAW_FD_FRAMES refused on '" + name + "': " + errno_text(errno));
    }
    fd = true;
  }
  const can_err_mask_t err_mask = kStateClasses;
  if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0) {
    return fail("CAN_RAW_ERR_FILTER: " + errno_text(errno));
  }
  const int on = 1;
  if (setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) < 0) {
    return fail("SO_RXQ_OVFL: " + errno_text(errno));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    return fail("bind to CAN interface '" + name + "': " + errno_text(errno));
  }
  return {std::unique_ptr<SocketCan>(new SocketCan(s, fd, config)), {}};
}

SocketCan::SocketCan(int socket_fd, bool fd, const SocketCanConfig& config)
    : fd_socket_(socket_fd), fd_(fd), config_(config) {}

SocketCan::~SocketCan() {
  if (fd_socket_ >= 0) close(fd_socket_);
}

Status SocketCan::set_filters(std::span<const Filter> filters) {
  std::vector<can_filter> k;
  k.reserve(filters.size());
  for (const Filter& f : filters) {
    can_filter cf{};
    cf.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    cf.can_mask = (f.mask & CAN_EFF_MASK) | (f.match_format ? CAN_EFF_FLAG : 0U) | CAN_RTR_FLAG;
    k.push_back(cf);
  }
  // An empty list (optlen 0) makes the kernel deliver no data frames, as Bus promises.
  const int r = setsockopt(fd_socket_, SOL_CAN_RAW, CAN_RAW_FILTER, k.empty() ? nullptr : k.data(),
                           static_cast<socklen_t>(k.size() * sizeof(can_filter)));
  return r == 0 ? Status::kOk : Status::kIoError;
}

Status SocketCan::set_receive_own(bool enabled) {
  const int v = enabled ? 1 : 0;
  return setsockopt(fd_socket_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &v, sizeof(v)) == 0 ? Status::kOk
                                                                                        : Status::kIoError;
}

Status SocketCan::set_error_mask(std::uint32_t classes) {
  user_error_mask_ = classes & error_class::kAll;
  const can_err_mask_t m = user_error_mask_ | kStateClasses;
  return setsockopt(fd_socket_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof(m)) == 0 ? Status::kOk
                                                                                     : Status::kIoError;
}

Status SocketCan::set_receive_buffer_bytes(int bytes) {
  return setsockopt(fd_socket_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes)) == 0 ? Status::kOk
                                                                                   : Status::kIoError;
}

Status SocketCan::write_frame(const void* frame, std::size_t size) {
  bool met_full = false;
  for (int attempt = 0;; ++attempt) {
    const ssize_t n = write(fd_socket_, frame, size);
    if (n == static_cast<ssize_t>(size)) {
      ++counters_.tx_frames;
      return Status::kOk;
    }
    const int e = n < 0 ? errno : EIO;
    if (e == ENETDOWN) {
      // A bus-off controller is taken down by the kernel: the device refuses frames.
      if (state_ != BusState::kBusOff) ++counters_.bus_off_events;
      state_ = BusState::kBusOff;
      return Status::kBusOff;
    }
    if (e == EINVAL) return Status::kInvalidFrame;
    if (e != ENOBUFS && e != EAGAIN) return Status::kIoError;
    if (!met_full) {
      met_full = true;
      ++counters_.tx_buffer_full;
    }
    if (attempt >= config_.enobufs_retries) {
      ++counters_.tx_dropped;
      return Status::kBufferFull;
    }
    ++counters_.tx_retries;
    // ENOBUFS comes from the device queue, which POLLOUT does not track: wait for POLLOUT (socket buffer)
    // and then at least the rest of the retry interval, so the queue can drain.
    const std::int64_t until = mono_ns() + config_.enobufs_wait_ns;
    pollfd p{fd_socket_, POLLOUT, 0};
    (void)poll(&p, 1, poll_ms(config_.enobufs_wait_ns));
    const std::int64_t rest = until - mono_ns();
    if (rest > 0) {
      timespec ts{0, static_cast<long>(rest)};
      nanosleep(&ts, nullptr);
    }
  }
}

Status SocketCan::send(const Frame& frame) {
  if (!is_valid(frame)) return Status::kInvalidFrame;
  if (frame.fd && !fd_) return Status::kFdDisabled;
  if (state_ == BusState::kBusOff) return Status::kBusOff;
  const canid_t id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  if (frame.fd) {
    canfd_frame cf{};
    cf.can_id = id;
    cf.len = frame.len;
    cf.flags = static_cast<__u8>((frame.brs ? CANFD_BRS : 0) | (frame.esi ? CANFD_ESI : 0));
    std::memcpy(cf.data, frame.data.data(), frame.len);
    return write_frame(&cf, CANFD_MTU);
  }
  can_frame cf{};
  cf.can_id = id;
  cf.len = frame.len;
  std::memcpy(cf.data, frame.data.data(), frame.len);
  return write_frame(&cf, CAN_MTU);
}

Status SocketCan::send_error(const ErrorFrame& error) {
  can_frame cf{};
  cf.can_id = CAN_ERR_FLAG | (error.classes & error_class::kAll);
  cf.len = CAN_ERR_DLC;
  std::memcpy(cf.data, error.data.data(), error.data.size());
  return write_frame(&cf, CAN_MTU);
}

Status SocketCan::receive(Received& out, std::chrono::nanoseconds timeout) {
  const std::int64_t deadline = mono_ns() + std::max<std::int64_t>(timeout.count(), 0);
  for (;;) {
    canfd_frame cf{};
    iovec iov{&cf, sizeof(cf)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t)) * 2];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_socket_, &msg, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) return Status::kIoError;
      const std::int64_t left = deadline - mono_ns();
      if (left <= 0) return Status::kTimeout;
      pollfd p{fd_socket_, POLLIN, 0};
      const int r = poll(&p, 1, poll_ms(left));
      if (r < 0 && errno != EINTR) return Status::kIoError;
      continue;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        counters_.rx_overflow += drops - kernel_drops_seen_;  // the kernel's counter is cumulative
        kernel_drops_seen_ = drops;
      }
    }
    if (n != CAN_MTU && n != CANFD_MTU) continue;
    const bool own = (msg.msg_flags & MSG_CONFIRM) != 0;
    out.rx_time_ns = mono_ns();
    out.bus_arrival_ns = 0;
    out.own = own;
    if (cf.can_id & CAN_ERR_FLAG) {
      ErrorFrame e;
      e.classes = cf.can_id & CAN_ERR_MASK & error_class::kAll;
      std::memcpy(e.data.data(), cf.data, e.data.size());
      note_error_frame(e, state_, counters_);
      if ((e.classes & user_error_mask_) == 0) continue;
      out.is_error = true;
      out.error = e;
      return Status::kOk;
    }
    if (cf.can_id & CAN_RTR_FLAG) continue;  // remote frames are not part of focrt's protocol
    Frame f;
    f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.fd = n == CANFD_MTU;
    f.brs = f.fd && (cf.flags & CANFD_BRS) != 0;
    f.esi = f.fd && (cf.flags & CANFD_ESI) != 0;
    f.len = std::min<std::uint8_t>(cf.len, f.fd ? kMaxFdLen : kMaxClassicLen);
    std::memcpy(f.data.data(), cf.data, f.len);
    out.is_error = false;
    out.frame = f;
    ++counters_.rx_frames;
    return Status::kOk;
  }
}

}  // namespace focrt::can
