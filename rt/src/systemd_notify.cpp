#include "focrt/rt/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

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
  sd_notify(0, "WATCHDOG=1");
  return true;
}

}  // namespace focrt::rt
