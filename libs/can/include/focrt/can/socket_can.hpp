// SocketCAN backend of the bus interface: one PF_CAN raw socket bound to one interface, CAN-FD frames on
// when the interface's MTU allows, id/mask filters (CAN_RAW_FILTER), error frames (CAN_RAW_ERR_FILTER) turned
// into the bus state, own frames only on request (CAN_RAW_RECV_OWN_MSGS), kernel receive drops counted
// (SO_RXQ_OVFL). A full transmit queue (ENOBUFS) is retried a bounded number of times, never spun on forever.
// Opening never throws: a missing interface or a kernel without PF_CAN comes back as a message that says
// how to fix it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "focrt/can/bus.hpp"

namespace focrt::can {

struct SocketCanConfig {
  std::string interface = "can0";
  bool fd = true;                          // request CAN_RAW_FD_FRAMES (needs MTU 72 on the interface)
  int enobufs_retries = 5;                 // after ENOBUFS: wait for POLLOUT, then try again, this often
  std::int64_t enobufs_wait_ns = 200'000;  // each retry waits at least this long
};

class SocketCan;
struct SocketCanOpen {
  std::unique_ptr<SocketCan> bus;  // null on failure
  std::string error;
};

class SocketCan final : public Bus {
 public:
  [[nodiscard]] static SocketCanOpen open(const SocketCanConfig& config);
  // True when this kernel offers PF_CAN raw sockets (false on kernels built without CAN).
  [[nodiscard]] static bool kernel_supports_can();
  // Creates a vcan interface with this MTU (72: CAN-FD, 16: classic) and sets it up (rtnetlink; needs
  // CAP_NET_ADMIN). An existing interface of that name is only set up. Empty on success, else the reason.
  [[nodiscard]] static std::string create_vcan(const std::string& name, std::uint32_t mtu = 72);

  // Sets the bit rates of a CAN controller interface and brings it up (rtnetlink, like `ip link set NAME up
  // type can bitrate N [dbitrate M fd on] restart-ms R`; needs CAP_NET_ADMIN). data_bps 0 = classic CAN.
  // Empty on success, else the reason.
  [[nodiscard]] static std::string configure_controller(const std::string& name, std::uint32_t nominal_bps,
                                                        std::uint32_t data_bps, std::uint32_t restart_ms);

  ~SocketCan() override;

  [[nodiscard]] Status send(const Frame& frame) override;
  [[nodiscard]] Status receive(Received& out, std::chrono::nanoseconds timeout) override;
  [[nodiscard]] Status set_filters(std::span<const Filter> filters) override;
  [[nodiscard]] Status set_receive_own(bool enabled) override;
  [[nodiscard]] Status set_error_mask(std::uint32_t classes) override;
  [[nodiscard]] Status send_error(const ErrorFrame& error) override;
  [[nodiscard]] BusState bus_state() const override { return state_; }
  [[nodiscard]] BusCounters counters() const override { return counters_; }
  [[nodiscard]] bool fd_enabled() const override { return fd_; }

  [[nodiscard]] int native_handle() const { return fd_socket_; }
  // Shrinks the kernel receive buffer (SO_RCVBUF) so receive overflow can be provoked in tests.
  [[nodiscard]] Status set_receive_buffer_bytes(int bytes);

 private:
  SocketCan(int socket_fd, bool fd, const SocketCanConfig& config);
  [[nodiscard]] Status write_frame(const void* frame, std::size_t size);

  int fd_socket_ = -1;
  bool fd_ = false;
  SocketCanConfig config_;
  std::uint32_t user_error_mask_ = 0;
  std::uint32_t kernel_drops_seen_ = 0;
  BusState state_ = BusState::kErrorActive;
  BusCounters counters_{};
};

}  // namespace focrt::can
