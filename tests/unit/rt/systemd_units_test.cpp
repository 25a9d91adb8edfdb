// The shipped systemd units: syntactically valid for systemd (systemd-analyze verify, when available) and
// in step with the process table.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "focrt/rt/process_table.hpp"

namespace focrt::rt {
namespace {

namespace fs = std::filesystem;

std::map<std::string, std::string> read_keys(const fs::path& unit) {
  std::map<std::string, std::string> keys;
  std::ifstream in(unit);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) keys[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return keys;
}

TEST(SystemdUnits, EveryTableProcessWithAUnitMatchesTheTable) {
  int checked = 0;
  for (const ProcessRtSpec& p : kProcessTable) {
    std::string file(p.name);
    file += ".service";
    const fs::path unit = fs::path(FOCRT_SYSTEMD_UNIT_DIR) / file;
    if (p.name == "iox-roudi") continue;
    ASSERT_TRUE(fs::exists(unit)) << unit;
    auto keys = read_keys(unit);
    EXPECT_EQ(keys["Type"], "notify") << p.name;
    EXPECT_FALSE(keys["WatchdogSec"].empty()) << p.name;
    EXPECT_EQ(keys["LimitMEMLOCK"], "infinity") << p.name;
    EXPECT_EQ(keys["CPUAffinity"], std::to_string(p.cpu)) << p.name;
    if (p.policy == SchedPolicy::kFifo) {
      EXPECT_EQ(keys["CPUSchedulingPolicy"], "fifo") << p.name;
      EXPECT_EQ(keys["CPUSchedulingPriority"], std::to_string(p.priority)) << p.name;
      EXPECT_EQ(keys["LimitRTPRIO"], std::to_string(p.priority)) << p.name;
    } else {
      EXPECT_EQ(keys["CPUSchedulingPolicy"], "other") << p.name;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(SystemdUnits, SystemdAnalyzeVerifyAcceptsEveryUnit) {
  if (std::system("command -v systemd-analyze >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "systemd-analyze is not installed";
  }
  // verify also checks that ExecStart binaries exist: point the units at stand-in executables (the real
  // binaries are installed later), keeping every other line as shipped.
  std::string dir_name = "focrt-units-";
  dir_name += std::to_string(getpid());
  const fs::path dir = fs::temp_directory_path() / dir_name;
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  std::string units;
  for (const auto& entry : fs::directory_iterator(FOCRT_SYSTEMD_UNIT_DIR)) {
    std::ifstream in(entry.path());
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    std::smatch m;
    const std::regex exec(R"(ExecStart=/usr/local/bin/([a-z-]+))");
    if (std::regex_search(text, m, exec)) {
      const fs::path stand_in = dir / "bin" / m[1].str();
      fs::copy_file("/bin/true", stand_in, fs::copy_options::overwrite_existing);
      std::string replacement = "ExecStart=";
      replacement += (dir / "bin").string();
      replacement += "/$1";
      text = std::regex_replace(text, exec, replacement);
    }
    std::ofstream(dir / entry.path().filename()) << text;
    units += ' ';
    units += (dir / entry.path().filename()).string();
  }
  const std::string log = (dir / "verify.log").string();
  std::string cmd = "SYSTEMD_UNIT_PATH=";
  cmd += dir.string();
  cmd += ": systemd-analyze verify --man=no";
  cmd += units;
  cmd += " >";
  cmd += log;
  cmd += " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream out;
  out << in.rdbuf();
  EXPECT_EQ(WEXITSTATUS(rc), 0) << out.str();
  // verify exits 0 on some warnings; none of these units should produce any output at all.
  EXPECT_EQ(out.str(), "") << out.str();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace focrt::rt
