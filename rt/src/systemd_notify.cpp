#include "focrt/rt/systemd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "focrt/rt/clock.hpp"

namespace focrt::rt {

SystemdNotifier::SystemdNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) {
    watchdog_interval_ns_ = static_cast<std::int64_t>(usec) * 1000;
  }
  last_kick_ns_ = now_ns();
  if (watchdog_interval_ns_ > 0) {
    // NOTIFY_SOCKET is a path, or an abstract socket name when it starts with '@'.
    sockaddr_un addr{};
    static_assert(sizeof(addr) <= sizeof(kick_addr_));
    addr.sun_family = AF_UNIX;
    const std::size_t len = std::strlen(socket);
    if (len < sizeof(addr.sun_path)) {
      std::memcpy(addr.sun_path, socket, len);
      if (socket[0] == '@') addr.sun_path[0] = '\0';
      kick_addr_len_ =
          static_cast<unsigned>(offsetof(sockaddr_un, sun_path) + len + (socket[0] == '@' ? 0 : 1));
      std::memcpy(kick_addr_, &addr, sizeof(addr));
      kick_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    }
  }
}

SystemdNotifier::~SystemdNotifier() {
  if (kick_fd_ >= 0) close(kick_fd_);
}

void SystemdNotifier::ready() {
  if (enabled_) sd_notify(0, "READY=1");
}

void SystemdNotifier::stopping() {
  if (enabled_) sd_notify(0, "STOPPING=1");
}

void SystemdNotifier::status(const std::string& text) {
  if (enabled_) sd_notifyf(0, "STATUS=%s", text.c_str());
}

bool SystemdNotifier::kick_if_due(std::int64_t now) noexcept {
  if (!enabled_ || watchdog_interval_ns_ <= 0) return false;
  if (now - last_kick_ns_ < watchdog_interval_ns_ / 2) return false;
  last_kick_ns_ = now;
  static constexpr char kMsg[] = "WATCHDOG=1";
  const ssize_t sent = kick_fd_ < 0 ? -1
                                    : sendto(kick_fd_, kMsg, sizeof(kMsg) - 1, MSG_NOSIGNAL | MSG_DONTWAIT,
                                             reinterpret_cast<const sockaddr*>(kick_addr_), kick_addr_len_);
  if (sent != static_cast<ssize_t>(sizeof(kMsg) - 1)) {
    ++kick_failures_;
    return false;
  }
  return true;
}

}  // namespace focrt::rt
