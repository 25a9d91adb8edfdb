// A child process for the multi-process tests: started with posix_spawn, its stdout (and, by default,
// stderr) captured in a file the test reads while it runs. The destructor kills and reaps a child that
// is still running and removes the file, so a failed ASSERT never leaves a process behind. Test code only.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace focrt::test {

// The whole file, or "" if it cannot be read.
std::string read_file(const std::string& path);

class ChildProcess {
 public:
  // args[0] is the executable's path. An empty output_path picks a unique file under /tmp.
  explicit ChildProcess(std::vector<std::string> args, std::string output_path = {},
                        bool merge_stderr = true);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool ok() const { return ok_; }  // spawned
  pid_t pid() const { return pid_; }
  std::string output() const { return read_file(output_path_); }
  // Polls the output until it contains `text`.
  bool wait_for_text(const std::string& text, double timeout_s) const;
  void signal(int sig) const;
  // Exit status (128 + signal number if killed by a signal), or -1 if it has not exited within timeout_s.
  int wait_exit(double timeout_s);

 private:
  std::string output_path_;
  pid_t pid_ = -1;
  bool ok_ = false;
  bool reaped_ = false;
};

}  // namespace focrt::test
