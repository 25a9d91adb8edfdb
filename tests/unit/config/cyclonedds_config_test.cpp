// config/cyclonedds.xml: loopback only, no multicast, and accepted by Cyclone DDS itself.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace {

const std::string kXml = std::string(FOCRT_CONFIG_DIR) + "/cyclonedds.xml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(CycloneDdsConfig, IsLoopbackOnlyWithoutMulticast) {
  const std::string xml = slurp(kXml);
  ASSERT_FALSE(xml.empty());
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<MaxAutoParticipantIndex>"), std::string::npos);
}

TEST(CycloneDdsConfig, CycloneAcceptsTheFile) {
  if (std::system("command -v ddsperf >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "ddsperf (cyclonedds-tools) not installed";
  std::string log = "/tmp/focrt-cyclone-config-";
  log += std::to_string(getpid());
  log += ".log";
  std::string cmd = "CYCLONEDDS_URI=file://";
  cmd += kXml;
  cmd += " timeout 5 ddsperf -D 1 sub >";
  cmd += log;
  cmd += " 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string out = slurp(log);
  std::remove(log.c_str());
  EXPECT_EQ(out.find("config:"), std::string::npos) << out;  // Cyclone reports config errors this way
  EXPECT_EQ(out.find("failed"), std::string::npos) << out;
  EXPECT_NE(out.find("participant"), std::string::npos) << out;
  EXPECT_EQ(WEXITSTATUS(rc), 0) << out;
}

}  // namespace
