// A test's own RouDi for the single-process integration tests that need one to themselves. Header-only;
// its users link focrt::ipc.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <utility>

#include "focrt/ipc/runtime.hpp"

namespace focrt::test {

// Starts RouDi with the TOML file `roudi_config` into `roudi`. Skips the test when another RouDi runs on
// this host and fails it when RouDi does not start; in both cases `roudi` stays empty and the test returns.
inline void start_own_roudi(std::optional<ipc::RoudiProcess>& roudi, const std::string& roudi_config) {
  if (ipc::roudi_running()) GTEST_SKIP() << "another RouDi runs on this host; this test needs its own";
  ipc::RoudiProcess::Options o;
  o.config_file = roudi_config;
  auto r = ipc::RoudiProcess::start(o);
  ASSERT_TRUE(r.ok()) << r.error();
  roudi.emplace(std::move(*r));
}

}  // namespace focrt::test
