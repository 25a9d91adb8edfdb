// SystemdNotifier: the sd_notify(3) side of a Type=notify unit — READY=1 once the process is active,
// WATCHDOG=1 at half the unit's WatchdogSec, STOPPING=1 on the way out. Outside systemd (no NOTIFY_SOCKET)
// every call is a cheap no-op, so processes call it unconditionally. kick_if_due() is meant for the RT loop:
// it reads the clock and sends (one datagram, a few syscalls) only when half the watchdog interval has
// passed since the last kick, i.e. a handful of times per WatchdogSec; the loop being alive is exactly what
// the kick asserts.
#pragma once

#include <cstdint>
#include <string>

namespace focrt::rt {

class SystemdNotifier {
 public:
  // Reads NOTIFY_SOCKET and WATCHDOG_USEC (sd_watchdog_enabled) once.
  SystemdNotifier();
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool enabled() const noexcept { return enabled_; }  // running under systemd with notification
  std::int64_t watchdog_interval_ns() const noexcept { return watchdog_interval_ns_; }  // 0 = no watchdog

  void ready();
  void stopping();
  void status(const std::string& text);
  // RT: sends WATCHDOG=1 if at least half the watchdog interval has passed since the last kick.
  // Returns true when it sent one.
  bool kick_if_due(std::int64_t now_ns) noexcept;
  // Kicks that were due but could not be sent (queue full or socket error).
  std::uint64_t kick_failures() const noexcept { return kick_failures_; }

 private:
  bool enabled_ = false;
  std::int64_t watchdog_interval_ns_ = 0;
  std::int64_t last_kick_ns_ = 0;
  std::uint64_t kick_failures_ = 0;
  int kick_fd_ = -1;
  unsigned char kick_addr_[112] = {};  // sockaddr_un of NOTIFY_SOCKET
  unsigned kick_addr_len_ = 0;
};

}  // namespace focrt::rt
