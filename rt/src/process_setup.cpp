#include "focrt/rt/process_setup.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

namespace focrt::rt {
namespace {

std::string errno_text(int err) {
  return std::string(std::strerror(err));
}

std::string rlimit_text(int resource) {
  rlimit lim{};
  if (getrlimit(resource, &lim) != 0) return "unknown";
  if (lim.rlim_cur == RLIM_INFINITY) return "unlimited";
  return std::to_string(lim.rlim_cur);
}

void append_line(std::string& s, const std::string& line) {
  if (!s.empty()) s += '\n';
  s += line;
}

}  // namespace

bool non_rt_allowed_by_env() {
  const char* v = std::getenv("FOCRT_ALLOW_NON_RT");
  return v != nullptr && std::strcmp(v, "1") == 0;
}

__attribute__((noinline)) void prefault_stack(std::size_t bytes) noexcept {
  if (bytes == 0) return;
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  const long page = sysconf(_SC_PAGESIZE);
  const std::size_t step = page > 0 ? static_cast<std::size_t>(page) : 4096;
  for (std::size_t i = 0; i < bytes; i += step) p[i] = 0;
  p[bytes - 1] = 0;
}

RtSetupReport setup_realtime(const RtConfig& config) {
  RtSetupReport report;
  const bool fallback_allowed = config.allow_non_rt || non_rt_allowed_by_env();
  const std::string who = config.process_name.empty() ? std::string("process") : config.process_name;
  std::string warnings;

  auto fail_or_warn = [&](const std::string& problem, const std::string& fix) -> bool {
    if (fallback_allowed) {
      report.fallback = true;
      append_line(warnings,
                  "warning: " + who + ": " + problem + "; continuing without it (development fallback)");
      return true;
    }
    report.ok = false;
    report.message = who + ": " + problem + ". " + fix +
                     " For development only, set FOCRT_ALLOW_NON_RT=1 (or `allow_non_rt: true` in the "
                     "deployment) to run SCHED_OTHER with a warning.";
    return false;
  };

  // 1. Scheduling policy and priority.
  if (config.policy == SchedPolicy::kFifo) {
    if (config.priority < kMinFifoPriority || config.priority > kMaxFifoPriority) {
      report.message = who + ": SCHED_FIFO priority " + std::to_string(config.priority) + " is outside " +
                       std::to_string(kMinFifoPriority) + ".." + std::to_string(kMaxFifoPriority) +
                       " (99 is reserved for kernel threads)";
      return report;
    }
    sched_param param{};
    param.sched_priority = config.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
      report.realtime = true;
    } else {
      const int err = errno;
      const std::string problem = "cannot use SCHED_FIFO priority " + std::to_string(config.priority) +
                                  " (sched_setscheduler: " + errno_text(err) +
                                  "; RLIMIT_RTPRIO = " + rlimit_text(RLIMIT_RTPRIO) + ")";
      const std::string fix = "Run as root or with CAP_SYS_NICE, or raise RLIMIT_RTPRIO to >= " +
                              std::to_string(config.priority) +
                              " (systemd: LimitRTPRIO=; shell: /etc/security/limits.conf `rtprio`).";
      if (!fail_or_warn(problem, fix)) return report;
    }
  }

  // 2. CPU affinity.
  if (config.cpu >= 0) {
    const long cpus = sysconf(_SC_NPROCESSORS_CONF);
    cpu_set_t set;
    CPU_ZERO(&set);
    if (config.cpu >= CPU_SETSIZE) {
      report.message = who + ": CPU " + std::to_string(config.cpu) + " is beyond CPU_SETSIZE";
      return report;
    }
    CPU_SET(static_cast<unsigned>(config.cpu), &set);
    if (sched_setaffinity(0, sizeof(set), &set) == 0) {
      report.affinity_set = true;
    } else {
      const int err = errno;
      const std::string problem = "cannot pin to CPU " + std::to_string(config.cpu) +
                                  " (sched_setaffinity: " + errno_text(err) + "; this machine has " +
                                  std::to_string(cpus) + " CPUs)";
      if (!fail_or_warn(problem,
                        "Choose a CPU that exists and is in this process's cpuset "
                        "(the deployment's `processes:` section overrides the table).")) {
        return report;
      }
    }
  }

  // 3. Memory: lock everything now and later, and keep malloc from returning memory to the kernel (which
  //    would make the next allocation page-fault again).
  if (config.lock_memory) {
#if defined(__SANITIZE_ADDRESS__)
    append_line(warnings, "warning: " + who +
                              ": mlockall skipped (AddressSanitizer reserves terabytes of shadow "
                              "memory); sanitizer builds are not real-time builds");
#else
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report.memory_locked = true;
    } else {
      const int err = errno;
      const std::string problem = "cannot lock memory (mlockall: " + errno_text(err) +
                                  "; RLIMIT_MEMLOCK = " + rlimit_text(RLIMIT_MEMLOCK) + " bytes)";
      if (!fail_or_warn(problem,
                        "Run as root or with CAP_IPC_LOCK, or raise RLIMIT_MEMLOCK "
                        "(systemd: LimitMEMLOCK=infinity; shell: limits.conf `memlock`).")) {
        return report;
      }
    }
#endif
  }

  // 4. Stack.
  prefault_stack(config.prefault_stack_bytes);

  report.ok = true;
  report.message = warnings;
  return report;
}

bool raise_thread_one_fifo_priority() noexcept {
  // The kernel's view of this thread, not glibc's: pthread_getschedparam() answers from a per-thread cache
  // that a thread inherits from its creator, and that cache goes stale when the creator changed its policy
  // with sched_setscheduler() (as setup_realtime does) after glibc had cached it. On Linux the sched_*
  // calls with pid 0 act on the calling thread.
  if (sched_getscheduler(0) != SCHED_FIFO) return false;
  sched_param sp{};
  if (sched_getparam(0, &sp) != 0 || sp.sched_priority >= sched_get_priority_max(SCHED_FIFO)) return false;
  sp.sched_priority += 1;
  return sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
}

void leave_realtime() noexcept {
  sched_param p{};
  (void)sched_setscheduler(0, SCHED_OTHER, &p);
  cpu_set_t all;
  CPU_ZERO(&all);
  for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
  (void)sched_setaffinity(0, sizeof(all), &all);
}

}  // namespace focrt::rt
