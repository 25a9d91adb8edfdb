// Helpers shared by the iceoryx integration tests: run the peer binary, wait for it.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace focrt::ipc::test {

// Starts `path args...` with stdout/stderr redirected to `log_file`. Returns the pid or -1.
pid_t spawn(const std::string& path, const std::vector<std::string>& args, const std::string& log_file);
// Waits for `pid` up to `timeout`; the exit status, or nullopt if it is still running (then killed).
std::optional<int> wait_exit(pid_t pid, std::chrono::milliseconds timeout);
std::string read_file(const std::string& path);

}  // namespace focrt::ipc::test
