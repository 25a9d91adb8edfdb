// Launch (focrt launch as an object) with fake children (fake_child: real processes that report READY=1
// on their NOTIFY_SOCKET after a delay, never, or exit early, and journal what they did with timestamps)
// and a fake RouDi: the start order waits on each child's own readiness, a child that dies early or never
// becomes ready ends the launch with exit 1 and a summary naming it, a RouDi that dies stops the stack with
// exit 4 before the children are stopped, and a RouDi that was already running is left alone.
#include "focrt/stack_tools/launch.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "focrt/rt/clock.hpp"

namespace fs = focrt::stack_tools;

namespace {

struct RoudiEvents {
  bool start_called = false;
  std::string config_file;
  std::int64_t started_ns = 0;
  std::int64_t stopped_ns = 0;
  int stops = 0;
};

class FakeRoudi final : public fs::RoudiControl {
 public:
  FakeRoudi(RoudiEvents* e, bool running, std::int64_t dies_after_ns = -1)
      : e_(e), running_(running), dies_after_ns_(dies_after_ns) {}
  bool already_running() override { return running_; }
  focrt::rt::Status start(const std::string& config_file, const std::string&) override {
    e_->start_called = true;
    e_->config_file = config_file;
    e_->started_ns = focrt::rt::now_ns();
    return focrt::rt::Status::success();
  }
  std::string check(std::int64_t now_ns) override {
    if (dies_after_ns_ >= 0 && now_ns - e_->started_ns >= dies_after_ns_) return "RouDi (pid 42) has exited";
    return "";
  }
  focrt::rt::Status stop(std::chrono::milliseconds) override {
    ++e_->stops;
    if (e_->stopped_ns == 0) e_->stopped_ns = focrt::rt::now_ns();
    return focrt::rt::Status::success();
  }

 private:
  RoudiEvents* e_;
  bool running_;
  std::int64_t dies_after_ns_;
};

struct Child {
  std::string name;
  std::vector<std::string> args;  // fake_child's behaviour
};

// One journal line: "<ns> <name> <what>".
struct Entry {
  std::int64_t ns;
  std::string name, what;
};

class LaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/focrt-launch-test-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    journal_ = dir_ + "/journal";
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  // A launch of sim_single_motor.yaml whose "stack" is `children`.
  int run(
      const std::vector<Child>& children, fs::LaunchOptions o = {}, bool roudi_running = false,
      std::int64_t roudi_dies_after_ns = -1, std::function<bool()> stop = [] { return false; }) {
    o.deployment_path = std::string(FOCRT_CONFIG_DIR) + "/sim_single_motor.yaml";
    o.log_dir = dir_;
    fs::LaunchHooks h;
    h.plan = [this, children](
                 const focrt::config::Deployment&,
                 const fs::StackPlanOptions& po) -> focrt::rt::Result<std::vector<fs::ChildSpec>> {
      ++plans_;
      std::vector<fs::ChildSpec> plan;
      for (const auto& c : children) {
        std::vector<std::string> args{c.name, journal_};
        args.insert(args.end(), c.args.begin(), c.args.end());
        plan.push_back(fs::ChildSpec{c.name, FAKE_CHILD, args, po.log_dir + "/" + c.name + ".log", {}, true});
      }
      return plan;
    };
    h.roudi = std::make_unique<FakeRoudi>(&roudi_, roudi_running, roudi_dies_after_ns);
    h.stop_requested = std::move(stop);
    h.remove_stale_rings = false;
    h.err = std::tmpfile();
    h.out = std::tmpfile();
    std::FILE* err = h.err;
    launch_.emplace(o, std::move(h));
    const int status = launch_->run();
    std::rewind(err);
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof(buf), err)) > 0) err_.append(buf, n);
    return status;
  }

  std::vector<Entry> journal() const {
    std::vector<Entry> out;
    std::ifstream f(journal_);
    Entry e;
    while (f >> e.ns >> e.name >> e.what) out.push_back(e);
    return out;
  }
  // Time of `name`'s `what` in the journal; -1 if absent.
  std::int64_t at(const std::string& name, const std::string& what) const {
    for (const auto& e : journal()) {
      if (e.name == name && e.what == what) return e.ns;
    }
    return -1;
  }

  std::string dir_, journal_, err_;
  RoudiEvents roudi_;
  int plans_ = 0;
  std::optional<fs::Launch> launch_;
};

TEST_F(LaunchTest, StartsEachProcessOnlyAfterThePreviousOneReportedReadyAndStopsInReverse) {
  fs::LaunchOptions o;
  o.duration_s = 0.3;
  const int status =
      run({{"first", {"--ready-after", "300"}}, {"second", {}}, {"third", {"--ready-after", "100"}}}, o);
  EXPECT_EQ(status, 0) << err_;
  const auto& s = launch_->summary();
  EXPECT_EQ(s.exit_code, 0);
  EXPECT_TRUE(s.failure.empty()) << s.failure;
  // Start order, each start after the previous READY=1 (no sleep would know the first needs 300 ms).
  ASSERT_GT(at("first", "ready"), 0) << err_;
  EXPECT_GT(at("first", "ready") - at("first", "start"), 290'000'000);
  EXPECT_GT(at("second", "start"), at("first", "ready"));
  EXPECT_GT(at("third", "start"), at("second", "ready"));
  // Stopped in reverse order.
  EXPECT_LT(at("third", "sigterm"), at("second", "sigterm"));
  EXPECT_LT(at("second", "sigterm"), at("first", "sigterm"));
  ASSERT_EQ(s.processes.size(), 3u);
  for (const auto& p : s.processes) {
    EXPECT_TRUE(p.ready) << p.name;
    EXPECT_TRUE(p.ended && p.clean_exit) << p.name << ": " << p.exit;
  }
  EXPECT_GE(s.processes[0].ready_after_s, 0.29);
  EXPECT_LT(s.processes[1].ready_after_s, s.processes[0].ready_after_s);
  EXPECT_EQ(s.exit_lines.size(), 3u);  // each child's "<name>: exit: ..." line, read from its log
  // RouDi: started with the roudi.toml beside the deployment, stopped after every child.
  EXPECT_TRUE(s.roudi_started);
  EXPECT_EQ(roudi_.config_file, std::string(FOCRT_CONFIG_DIR) + "/roudi.toml");
  EXPECT_GT(roudi_.stopped_ns, at("first", "sigterm"));
  EXPECT_NE(err_.find("started first (pid "), std::string::npos) << err_;
  EXPECT_NE(err_.find("first ready after 0."), std::string::npos) << err_;
  EXPECT_NE(err_.find(": 3 processes started, logs in " + dir_), std::string::npos) << err_;
}

TEST_F(LaunchTest, AChildThatDiesDuringStartUpEndsTheLaunchWithExitOneAndIsNamed) {
  const int status =
      run({{"first", {}}, {"second", {"--never-ready", "--exit-after", "50", "3"}}, {"third", {}}});
  EXPECT_EQ(status, 1) << err_;
  const auto& s = launch_->summary();
  ASSERT_EQ(s.processes.size(), 2u);  // third never started
  EXPECT_EQ(at("third", "start"), -1);
  const std::string expected = "second (pid " + std::to_string(s.processes[1].pid) + ") exited with status 3";
  EXPECT_EQ(s.failure, expected + " during start-up");
  EXPECT_NE(err_.find("focrt launch: " + expected + " during start-up (log: " + dir_ + "/second.log)"),
            std::string::npos)
      << err_;
  EXPECT_FALSE(s.processes[1].clean_exit);
  EXPECT_GT(at("first", "sigterm"), 0);  // the rest was stopped
  EXPECT_EQ(roudi_.stops, 1);
}

TEST_F(LaunchTest, AChildThatNeverReportsReadyIsANamedTimeout) {
  fs::LaunchOptions o;
  o.ready_timeout_s = 0.3;
  const std::int64_t t0 = focrt::rt::now_ns();
  const int status = run({{"first", {}}, {"stuck", {"--never-ready"}}, {"third", {}}}, o);
  const double took_s = static_cast<double>(focrt::rt::now_ns() - t0) * 1e-9;
  EXPECT_EQ(status, 1) << err_;
  const auto& s = launch_->summary();
  ASSERT_EQ(s.processes.size(), 2u);
  EXPECT_EQ(s.failure,
            "stuck (pid " + std::to_string(s.processes[1].pid) + ") did not report ready within 0.3 s");
  EXPECT_FALSE(s.processes[1].ready);
  EXPECT_GE(took_s, 0.3);
  EXPECT_LT(took_s, 5.0);
  EXPECT_GT(at("stuck", "sigterm"), 0);
  EXPECT_EQ(at("third", "start"), -1);
}

TEST_F(LaunchTest, AChildThatDiesWhileRunningGivesExitOneAndStopOnExitEndsTheRun) {
  fs::LaunchOptions o;
  o.duration_s = 20.0;
  o.stop_on_exit = true;
  const std::int64_t t0 = focrt::rt::now_ns();
  const int status = run({{"first", {}}, {"second", {"--exit-after", "200", "5"}}}, o);
  EXPECT_EQ(status, 1) << err_;
  EXPECT_LT(static_cast<double>(focrt::rt::now_ns() - t0) * 1e-9, 5.0);  // not the 20 s duration
  const auto& s = launch_->summary();
  EXPECT_EQ(s.failure, "second (pid " + std::to_string(s.processes[1].pid) + ") exited with status 5");
  EXPECT_TRUE(s.processes[1].ready);
  EXPECT_GT(at("first", "sigterm"), 0);
}

TEST_F(LaunchTest, ARoudiThatDiesStopsTheStackWithExitFourAndIsStoppedBeforeTheChildren) {
  fs::LaunchOptions o;
  o.duration_s = 20.0;
  const int status = run({{"first", {}}, {"second", {}}}, o, false, 300'000'000);
  EXPECT_EQ(status, 4) << err_;
  const auto& s = launch_->summary();
  EXPECT_TRUE(s.roudi_failed);
  EXPECT_EQ(s.failure, "RouDi (pid 42) has exited");
  EXPECT_NE(err_.find("focrt launch: RouDi (pid 42) has exited; stopping the stack"), std::string::npos)
      << err_;
  ASSERT_GT(at("second", "sigterm"), 0);
  EXPECT_LT(roudi_.stopped_ns, at("second", "sigterm"));  // a wedged RouDi would hold them: it goes first
}

TEST_F(LaunchTest, ARoudiThatIsAlreadyRunningIsUsedAndLeftRunning) {
  fs::LaunchOptions o;
  o.duration_s = 0.1;
  EXPECT_EQ(run({{"first", {}}}, o, true), 0) << err_;
  EXPECT_FALSE(roudi_.start_called);
  EXPECT_EQ(roudi_.stops, 0);
  EXPECT_FALSE(launch_->summary().roudi_started);
  EXPECT_NE(err_.find("using the RouDi that is already running"), std::string::npos) << err_;
}

TEST_F(LaunchTest, AStopRequestDuringStartUpStopsWhatRunsAndStartsNothingMore) {
  const std::int64_t t0 = focrt::rt::now_ns();
  auto stop = [t0] { return focrt::rt::now_ns() - t0 > 300'000'000; };
  const int status = run({{"slow", {"--ready-after", "10000"}}, {"never", {}}}, {}, false, -1, stop);
  EXPECT_EQ(status, 0) << err_;
  EXPECT_EQ(at("never", "start"), -1);
  EXPECT_GT(at("slow", "sigterm"), 0);
  EXPECT_LT(static_cast<double>(focrt::rt::now_ns() - t0) * 1e-9, 5.0);
}

TEST_F(LaunchTest, ABadDeploymentStartsNothingWithExitTwo) {
  fs::LaunchOptions o;
  fs::LaunchHooks h;
  h.roudi = std::make_unique<FakeRoudi>(&roudi_, false);
  h.plan = [this](const focrt::config::Deployment&,
                  const fs::StackPlanOptions&) -> focrt::rt::Result<std::vector<fs::ChildSpec>> {
    ++plans_;
    return std::vector<fs::ChildSpec>{};
  };
  h.stop_requested = [] { return false; };
  h.err = std::tmpfile();
  o.deployment_path = dir_ + "/missing.yaml";
  fs::Launch l(o, std::move(h));
  EXPECT_EQ(l.run(), 2);
  EXPECT_EQ(plans_, 0);
  EXPECT_FALSE(roudi_.start_called);
  EXPECT_NE(l.summary().failure.find("missing.yaml"), std::string::npos) << l.summary().failure;
}

TEST_F(LaunchTest, LaunchOptionsKeepTheirSpellings) {
  fs::LaunchOptions o;
  focrt::cli::OptionParser p("focrt launch");
  fs::add_launch_options(p, o);
  const auto r =
      p.parse({"d.yaml", "--duration", "10", "--demo", "--stop-on-exit", "--bin-dir", "a", "--bin-dir", "b",
               "--log-dir", "/tmp/l", "--roudi-config", "r.toml", "--motor-sim-arg", "--plant-substeps",
               "--motor-sim-arg", "2", "--ready-timeout", "5"});
  ASSERT_EQ(r.outcome, focrt::cli::OptionParser::Outcome::kRun) << r.error;
  EXPECT_EQ(o.deployment_path, "d.yaml");
  EXPECT_DOUBLE_EQ(o.duration_s, 10.0);
  EXPECT_TRUE(o.demo);
  EXPECT_TRUE(o.stop_on_exit);
  EXPECT_EQ(o.bin_dirs, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.log_dir, "/tmp/l");
  EXPECT_EQ(o.roudi_config, "r.toml");
  EXPECT_EQ(o.motor_sim_args, (std::vector<std::string>{"--plant-substeps", "2"}));
  EXPECT_DOUBLE_EQ(o.ready_timeout_s, 5.0);
  EXPECT_EQ(p.parse({"d.yaml", "--duration", "1s"}).error, "--duration needs a number >= 0, got '1s'");
  EXPECT_EQ(p.parse({}).error, "expected one DEPLOYMENT.yaml, got 0");
}

}  // namespace
