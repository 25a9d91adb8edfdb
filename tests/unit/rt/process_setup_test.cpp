#include "focrt/rt/process_setup.hpp"

#include <gtest/gtest.h>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>
#include <thread>

#include <cstdlib>
#include <cstring>
#include <string>

namespace focrt::rt {
namespace {

// Runs `body` in a child process that has dropped root (uid/gid nobody), so it may not use SCHED_FIFO;
// returns the child's exit status. The child writes any failure text to stderr.
template <class Body>
int run_unprivileged(Body body) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (setgid(65534) != 0 || setuid(65534) != 0) _exit(77);
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 255;
}

RtConfig fifo_config(int priority) {
  RtConfig c;
  c.process_name = "test-process";
  c.policy = SchedPolicy::kFifo;
  c.priority = priority;
  c.lock_memory = false;
  c.prefault_stack_bytes = 64 * 1024;
  return c;
}

TEST(ProcessSetup, WithoutRtPermissionFailsWithAMessageThatSaysHowToFixIt) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  unsetenv("FOCRT_ALLOW_NON_RT");
  const int rc = run_unprivileged([] {
    const RtSetupReport r = setup_realtime(fifo_config(60));
    if (r.ok || r.realtime) return 1;
    for (const char* needle :
         {"test-process", "SCHED_FIFO priority 60", "LimitRTPRIO", "FOCRT_ALLOW_NON_RT=1"}) {
      if (r.message.find(needle) == std::string::npos) {
        fprintf(stderr, "missing '%s' in: %s\n", needle, r.message.c_str());
        return 2;
      }
    }
    return sched_getscheduler(0) == SCHED_OTHER ? 0 : 3;
  });
  if (rc == 77) GTEST_SKIP() << "cannot drop to uid 65534 here";
  EXPECT_EQ(rc, 0);
}

TEST(ProcessSetup, DevelopmentFallbackRunsSchedOtherWithAWarning) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  const int rc = run_unprivileged([] {
    setenv("FOCRT_ALLOW_NON_RT", "1", 1);
    const RtSetupReport r = setup_realtime(fifo_config(60));
    if (!r.ok || r.realtime || !r.fallback) return 1;
    if (r.message.find("warning") == std::string::npos) return 2;
    return sched_getscheduler(0) == SCHED_OTHER ? 0 : 3;
  });
  if (rc == 77) GTEST_SKIP() << "cannot drop to uid 65534 here";
  EXPECT_EQ(rc, 0);
}

TEST(ProcessSetup, DeploymentFlagAllowsTheFallbackToo) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  const int rc = run_unprivileged([] {
    unsetenv("FOCRT_ALLOW_NON_RT");
    RtConfig c = fifo_config(60);
    c.allow_non_rt = true;
    const RtSetupReport r = setup_realtime(c);
    return r.ok && r.fallback && !r.realtime ? 0 : 1;
  });
  if (rc == 77) GTEST_SKIP() << "cannot drop to uid 65534 here";
  EXPECT_EQ(rc, 0);
}

TEST(ProcessSetup, Priority99IsRejectedEvenWithTheFallback) {
  RtConfig c = fifo_config(99);
  c.allow_non_rt = true;
  const RtSetupReport r = setup_realtime(c);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("99"), std::string::npos);
}

TEST(ProcessSetup, PrivilegedProcessGetsSchedFifoAndTheAffinityAsked) {
  // In a child so the test runner itself stays SCHED_OTHER.
  const pid_t pid = fork();
  if (pid == 0) {
    RtConfig c = fifo_config(10);
    c.cpu = 0;
    const RtSetupReport r = setup_realtime(c);
    if (!r.ok) _exit(10);
    if (!r.realtime) _exit(11);
    sched_param p{};
    sched_getparam(0, &p);
    cpu_set_t set;
    CPU_ZERO(&set);
    sched_getaffinity(0, sizeof(set), &set);
    _exit(sched_getscheduler(0) == SCHED_FIFO && p.sched_priority == 10 && CPU_ISSET(0, &set) &&
                  CPU_COUNT(&set) == 1
              ? 0
              : 12);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 10) GTEST_SKIP() << "this machine does not allow SCHED_FIFO for this user";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(ProcessSetup, LeaveRealtimeRestoresSchedOtherOnEveryCpu) {
  const pid_t pid = fork();
  if (pid == 0) {
    RtConfig c = fifo_config(10);
    c.cpu = 0;
    const RtSetupReport r = setup_realtime(c);
    if (!r.ok || !r.realtime) _exit(10);
    leave_realtime();
    cpu_set_t set;
    CPU_ZERO(&set);
    sched_getaffinity(0, sizeof(set), &set);
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    _exit(sched_getscheduler(0) == SCHED_OTHER && CPU_COUNT(&set) == cpus ? 0 : 12);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 10) GTEST_SKIP() << "this machine does not allow SCHED_FIFO for this user";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(ProcessSetup, AHelperThreadRisesOneFifoPriorityAboveItsLoopAndNotWithoutFifo) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (raise_thread_one_fifo_priority()) _exit(11);  // SCHED_OTHER: nothing to raise
    const RtSetupReport r = setup_realtime(fifo_config(10));
    if (!r.ok || !r.realtime) _exit(10);
    int got = -1;
    std::thread helper([&] {
      if (!raise_thread_one_fifo_priority()) return;
      sched_param p{};  // the kernel's view (see raise_thread_one_fifo_priority)
      got = sched_getscheduler(0) == SCHED_FIFO && sched_getparam(0, &p) == 0 ? p.sched_priority : -1;
    });
    helper.join();
    sched_param self{};
    sched_getparam(0, &self);
    if (self.sched_priority != 10) _exit(13);         // the loop thread stays where it was
    _exit(got == 11 ? 0 : 20 + (got < 0 ? 0 : got));  // the helper rose by one
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 10) GTEST_SKIP() << "this machine does not allow SCHED_FIFO for this user";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(ProcessSetup, NonexistentCpuIsAnErrorThatNamesTheCpu) {
  const pid_t pid = fork();
  if (pid == 0) {
    RtConfig c;
    c.policy = SchedPolicy::kOther;
    c.cpu = 1000;
    c.lock_memory = false;
    unsetenv("FOCRT_ALLOW_NON_RT");
    const RtSetupReport r = setup_realtime(c);
    _exit(!r.ok && r.message.find("CPU 1000") != std::string::npos ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace focrt::rt
