// Real-time set-up of a process, done once in the "activate" step after everything is allocated: SCHED_FIFO
// priority, CPU affinity, mlockall(MCL_CURRENT | MCL_FUTURE), malloc tuned never to give memory back, and a
// pre-faulted stack. When the process may not use real-time scheduling it fails with a message that says why
// and how to fix it — unless the development fallback is allowed (deployment `allow_non_rt: true` or the
// environment variable FOCRT_ALLOW_NON_RT=1), in which case it keeps SCHED_OTHER and reports a warning.
// This unit never silently runs a process with less than it was asked for.
//
// Order matters: create the iceoryx runtime and ports first (their helper threads stay SCHED_OTHER), then
// call setup_realtime() from the thread that runs the loop (Linux scheduling attributes are per thread).
#pragma once

#include <cstddef>
#include <string>

namespace focrt::rt {

enum class SchedPolicy : unsigned char { kOther = 0, kFifo = 1 };

inline constexpr int kMinFifoPriority = 1;
inline constexpr int kMaxFifoPriority = 98;  // 99 is left to the kernel's watchdog/migration threads

struct RtConfig {
  std::string process_name;  // for messages
  SchedPolicy policy = SchedPolicy::kFifo;
  int priority = 50;  // 1..98 with kFifo; ignored with kOther
  int cpu = -1;       // pin the calling thread to this CPU; -1 = leave affinity alone
  bool lock_memory = true;
  std::size_t prefault_stack_bytes = 256 * 1024;
  bool allow_non_rt = false;  // development fallback (deployment flag); FOCRT_ALLOW_NON_RT=1 also allows it
};

struct RtSetupReport {
  bool ok = false;        // false: do not start the loop; `message` says why and how to fix it
  bool realtime = false;  // the requested SCHED_FIFO priority is in force
  bool fallback = false;  // the development fallback was used (see `message` for the warnings)
  bool memory_locked = false;
  bool affinity_set = false;
  std::string message;  // the error when !ok; warnings (one per line) when ok
};

// True when the environment variable FOCRT_ALLOW_NON_RT is set to "1".
bool non_rt_allowed_by_env();

[[nodiscard]] RtSetupReport setup_realtime(const RtConfig& config);

// Deactivate: back to SCHED_OTHER on every CPU for the calling thread, before the shutdown path.
// Exit-time work (iceoryx teardown, a sanitizer's leak check, whose helper thread a busy main thread would
// otherwise starve on the one pinned CPU) must not run at real-time priority. Never fails loudly: a
// process that could not become real-time has nothing to undo.
void leave_realtime() noexcept;

// For a helper thread of an RT loop (a bus receiver, the loop watchdog), called from that thread: one
// SCHED_FIFO priority above the one it inherited at creation, so the loop it serves or watches cannot
// starve it. A no-op without SCHED_FIFO or at the maximum priority; returns whether it raised.
bool raise_thread_one_fifo_priority() noexcept;

// Touches `bytes` of stack below the caller so the loop never page-faults on its stack.
void prefault_stack(std::size_t bytes) noexcept;

}  // namespace focrt::rt
