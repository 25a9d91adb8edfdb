// The stack benchmark: sim_quadruped.yaml (12 motors, 2 buses) at 1 kHz under `focrt launch`, then,
// in the same run and on the same private RouDi, a bare iceoryx three-hop chain of the same message types
// and sizes (MotorStates → JointCommands → MotorCommands) on the same ports (the processes' *_ports.hpp
// declarations) with the same priorities and CPUs, woken the same way (a 1 kHz clock_nanosleep timer, then
// WaitSets; no busy polling). Both latencies are measured the same
// way, from the messages' own timestamps: MotorCommands.publish_time_ns − publish time of the MotorStates
// it answers (the moment the vetted command becomes visible to the transport minus the moment the states
// did). Prints p50/p99/p99.9/max of both and their ratio, the transport's cycle jitter (wake-up lateness),
// overruns per 10,000 cycles and CPU per process.
//   bench_stack [--seconds S]          (default 12 s per part)
//   bench_stack --chain-node a|b|c     (internal: one node of the bare chain)
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "can_transport_ports.hpp"
#include "focrt/cli/option_parser.hpp"
#include "focrt/config/deployment.hpp"
#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/ipc/runtime.hpp"
#include "focrt/rt/clock.hpp"
#include "focrt/rt/data_loop.hpp"
#include "focrt/rt/latency_histogram.hpp"
#include "focrt/rt/periodic_loop.hpp"
#include "focrt/rt/process_setup.hpp"
#include "focrt/rt/process_table.hpp"
#include "focrt/rt/stop_signal.hpp"
#include "focrt/stack_tools/launcher.hpp"
#include "focrt/stack_tools/stack_probe.hpp"
#include "impedance_ports.hpp"
#include "supervisor_ports.hpp"

namespace fi = focrt::interfaces;
namespace ipc = focrt::ipc;
namespace rt = focrt::rt;
namespace fr = focrt::stack_tools;

namespace {

constexpr const char* kChainRobot = "benchchain";

std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return {};
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

void print_latency(const char* what, const rt::LatencyHistogram& h) {
  std::printf("  %-34s p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %7.1f us  (n=%llu)\n", what,
              static_cast<double>(h.percentile_ns(0.5)) * 1e-3,
              static_cast<double>(h.percentile_ns(0.99)) * 1e-3,
              static_cast<double>(h.percentile_ns(0.999)) * 1e-3, static_cast<double>(h.max_ns()) * 1e-3,
              static_cast<unsigned long long>(h.count()));
}

rt::RtConfig rt_of(const char* process) {
  const auto spec = rt::find_process_rt(process);
  rt::RtConfig c;
  c.process_name = process;
  c.policy = spec->policy;
  c.priority = spec->priority;
  c.cpu = spec->cpu;
  c.allow_non_rt = true;
  return c;
}

// ---- the bare chain: a = transport's role (timer), b = controller's, c = supervisor's.
int chain_node(const std::string& node) {
  (void)rt::install_stop_signal_handlers();
  if (auto s = ipc::init_runtime("bench-chain-" + node); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  if (node == "a") {
    auto pub = ipc::create_publisher(kChainRobot, focrt::can_transport_ports::kMotorStates);
    if (!pub) return 1;
    (void)rt::setup_realtime(rt_of(focrt::can_transport_ports::kProcess));
    rt::PeriodicLoop loop(1'000'000);
    std::uint64_t seq = 0;
    loop.run([&](const rt::CycleInfo& c) {
      pub->publish_with([&](fi::MotorStates& m) {
        m.motor_count = 12;
        m.seq = ++seq;
        m.sample_time_ns = c.release_ns;
        m.publish_time_ns = rt::now_ns();
      });
    });
    return 0;
  }
  if (node == "b") {
    auto sub = ipc::create_subscriber(kChainRobot, focrt::impedance_ports::kMotorStates);
    auto pub = ipc::create_publisher(kChainRobot, focrt::impedance_ports::kJointCommands);
    auto w = ipc::Waiter::create();
    if (!sub || !pub || !w || !w->attach(*sub)) return 1;
    (void)rt::setup_realtime(rt_of(focrt::impedance_ports::kProcess));
    rt::DataTriggeredLoop loop(100'000'000, 1'000'000);
    fi::MotorStates ms;
    std::uint64_t seq = 0;
    loop.run(
        *w,
        [&](const rt::DataCycleInfo&) {
          if (sub->take_latest(ms) == 0) return;
          pub->publish_with([&](fi::JointCommands& j) {
            j.joint_count = 12;
            j.seq = ++seq;
            j.source_seq = ms.seq;
            // Carries the states' publish time, so c can stamp its output like the supervisor does.
            j.source_sample_time_ns = ms.publish_time_ns;
            j.publish_time_ns = rt::now_ns();
          });
        },
        [](const rt::DataCycleInfo&) {});
    return 0;
  }
  auto sub = ipc::create_subscriber(kChainRobot, focrt::supervisor_ports::kJointCommands);
  auto pub = ipc::create_publisher(kChainRobot, focrt::supervisor_ports::kMotorCommands);
  auto w = ipc::Waiter::create();
  if (!sub || !pub || !w || !w->attach(*sub)) return 1;
  (void)rt::setup_realtime(rt_of(focrt::supervisor_ports::kProcess));
  rt::DataTriggeredLoop loop(100'000'000, 1'000'000);
  fi::JointCommands jc;
  std::uint64_t seq = 0;
  loop.run(
      *w,
      [&](const rt::DataCycleInfo&) {
        if (sub->take_latest(jc) == 0) return;
        pub->publish_with([&](fi::MotorCommands& m) {
          m.motor_count = 12;
          m.seq = ++seq;
          m.source_seq = jc.source_seq;
          m.source_sample_time_ns = jc.source_sample_time_ns;
          m.publish_time_ns = rt::now_ns();
        });
      },
      [](const rt::DataCycleInfo&) {});
  return 0;
}

std::map<pid_t, double> cpu_snapshot(const std::vector<std::pair<std::string, pid_t>>& pids) {
  std::map<pid_t, double> m;
  for (const auto& [n, p] : pids) m[p] = fr::process_cpu_seconds(p);
  return m;
}

void print_cpu(const std::vector<std::pair<std::string, pid_t>>& pids, const std::map<pid_t, double>& a,
               const std::map<pid_t, double>& b, double wall_s) {
  for (const auto& [n, p] : pids) {
    std::printf("    %-22s %5.1f %% of one CPU\n", n.c_str(), 100.0 * (b.at(p) - a.at(p)) / wall_s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 12.0;
  std::string node;
  focrt::cli::OptionParser cli(
      "bench_stack",
      "  The stack benchmark: sim_quadruped.yaml under focrt launch, then a bare iceoryx\n"
      "  three-hop chain on the same ports, priorities and CPUs.");
  cli.add_double("--seconds", "S", &seconds, "seconds per part (default 12)", focrt::cli::Range::above(0.0))
      .add_choice("--chain-node", {"a", "b", "c"}, &node, "internal: run one node of the bare chain");
  if (const auto exit_status = cli.parse(argc, argv)) return *exit_status;
  if (!node.empty()) return chain_node(node);
  // A private RouDi for the whole run; it is stopped at exit, after this process's runtime deregistered.
  static std::optional<ipc::RoudiProcess> roudi;
  if (ipc::roudi_running()) {
    std::fprintf(stderr, "bench_stack: a RouDi is already running on this host; stop it first\n");
    return 1;
  }
  ipc::RoudiProcess::Options ro;
  ro.config_file = FOCRT_CONFIG_DIR "/roudi.toml";
  auto r = ipc::RoudiProcess::start(ro);
  if (!r) {
    std::fprintf(stderr, "bench_stack: %s\n", r.error().c_str());
    return 1;
  }
  roudi.emplace(std::move(*r));
  std::atexit([] { (void)roudi->stop(); });
  if (auto s = ipc::init_runtime("bench-stack-" + std::to_string(::getpid())); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }

  // ---- part 1: the stack.
  // The shipped deployment with stale_cycles_limit 20: at 3 (3 ms) this loaded VM's simulator lag now and
  // then faults a motor stale, which ends the vetted commands the benchmark measures.
  const std::string dir = "/tmp/focrt-bench-stack-" + std::to_string(::getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::string yaml = read_file(FOCRT_CONFIG_DIR "/sim_quadruped.yaml");
  if (const auto p = yaml.find("stale_cycles_limit: 3"); p != std::string::npos)
    yaml.replace(p, 21, "stale_cycles_limit: 20");
  {
    std::FILE* f = std::fopen((dir + "/sim_quadruped.yaml").c_str(), "w");
    std::fwrite(yaml.data(), 1, yaml.size(), f);
    std::fclose(f);
  }
  auto dep = focrt::config::load_deployment(dir + "/sim_quadruped.yaml");
  if (!dep) {
    std::fprintf(stderr, "%s\n", dep.error().c_str());
    return 1;
  }
  auto probe = fr::StackProbe::create(*dep);
  if (!probe) return 1;
  fr::ProcessGroup launch;
  if (!launch
           .start({"focrt",
                   FOCRT_CLI,
                   {"launch", dir + "/sim_quadruped.yaml", "--log-dir", dir},
                   dir + "/launch.stderr",
                   {}})
           .ok()) {
    return 1;
  }
  // Wait for `running`, then measure for `seconds`.
  const std::int64_t give_up = rt::now_ns() + 30'000'000'000;
  while (rt::now_ns() < give_up) {
    probe->poll();
    const auto& s = probe->summary();
    if (s.have_supervisor && s.supervisor.state == fi::SupervisorState::kRunning) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!probe->summary().have_supervisor ||
      probe->summary().supervisor.state != fi::SupervisorState::kRunning) {
    std::fprintf(stderr, "bench_stack: the quadruped stack did not reach running\n%s\n",
                 read_file(dir + "/launch.stderr").c_str());
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Fresh figures from here on.
  auto measured = fr::StackProbe::create(*dep);
  if (!measured) return 1;
  probe.value().poll();
  std::vector<std::pair<std::string, pid_t>> pids;
  {
    const std::regex re("started (\\S+) \\(pid (\\d+)\\)");
    const std::string text = read_file(dir + "/launch.stderr");
    for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
      pids.emplace_back((*it)[1], static_cast<pid_t>(std::stoi((*it)[2])));
    }
    pids.emplace_back("iox-roudi", roudi->pid());
  }
  std::map<std::string, fi::LoopStats> stats0;
  for (const auto& ls : probe->summary().loop_stats) stats0[ls.process.data()] = ls;
  const auto cpu0 = cpu_snapshot(pids);
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    measured->poll();
    probe->poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  measured->poll();
  probe->poll();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto cpu1 = cpu_snapshot(pids);
  const fr::ProbeSummary stack = measured->summary();
  std::map<std::string, fi::LoopStats> stats1;
  for (const auto& ls : probe->summary().loop_stats) stats1[ls.process.data()] = ls;
  launch.stop_all(std::chrono::milliseconds(10000));

  // ---- part 2: the bare chain, same RouDi, same priorities and CPUs.
  const ipc::SubscriberOptions deep{.queue_capacity = 256};
  auto chain_states = ipc::subscribe_to(kChainRobot, focrt::can_transport_ports::kMotorStates, deep);
  auto chain_cmds = ipc::subscribe_to(kChainRobot, focrt::supervisor_ports::kMotorCommands, deep);
  if (!chain_states || !chain_cmds) return 1;
  fr::ProcessGroup chain;
  const std::string self = fr::self_directory() + "/bench_stack";
  for (const char* n : {"c", "b", "a"}) {
    if (!chain.start({std::string("chain-") + n, self, {"--chain-node", n}, dir + "/chain-" + n + ".log", {}})
             .ok())
      return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  fi::MotorCommands mc;
  fi::MotorStates ms;
  while (chain_cmds->take(mc)) {
  }
  while (chain_states->take(ms)) {
  }
  rt::LatencyHistogram chain_lat;
  std::vector<std::pair<std::string, pid_t>> chain_pids;
  for (const auto& c : chain.children()) chain_pids.emplace_back(c.spec.name, c.pid);
  const auto ccpu0 = cpu_snapshot(chain_pids);
  std::uint64_t chain_states_n = 0;
  const auto c0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - c0 < std::chrono::duration<double>(seconds)) {
    while (chain_states->take(ms)) ++chain_states_n;
    while (chain_cmds->take(mc)) chain_lat.record(mc.publish_time_ns - mc.source_sample_time_ns);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const double cwall = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  const auto ccpu1 = cpu_snapshot(chain_pids);
  chain.stop_all(std::chrono::milliseconds(5000));

  // ---- report
  std::printf("bench_stack: sim_quadruped.yaml, 12 motors on 2 simulated buses, 1 kHz, %.1f s measured\n",
              wall);
  std::printf("  MotorStates %llu (%.1f Hz), vetted commands matched %llu, probe queue losses %llu\n",
              static_cast<unsigned long long>(stack.states), stack.cycle_rate_hz,
              static_cast<unsigned long long>(stack.vetted),
              static_cast<unsigned long long>(stack.states_gaps));
  std::printf("  supervisor at the end: %s, fault %s (motor %u, code %u)\n",
              focrt::interfaces::supervisor_state_name(stack.supervisor.state),
              fi::fault_reason_name(stack.supervisor.fault_reason), stack.supervisor.faulted_motor_id,
              stack.supervisor.fault_code);
  print_latency("end-to-end (states -> vetted cmd)", stack.e2e);
  print_latency("bare iceoryx 3-hop chain", chain_lat);
  const double r50 =
      static_cast<double>(stack.e2e.percentile_ns(0.5)) / static_cast<double>(chain_lat.percentile_ns(0.5));
  const double r99 =
      static_cast<double>(stack.e2e.percentile_ns(0.99)) / static_cast<double>(chain_lat.percentile_ns(0.99));
  std::printf(
      "  ratio stack/chain                  p50 %.2fx  p99 %.2fx   (goal <= 1.5x; goal p99 <= 200 us: %s)\n",
      r50, r99, stack.e2e.percentile_ns(0.99) <= 200'000 ? "met" : "NOT met");
  std::printf("  per process over the window (LoopStats deltas):\n");
  for (const auto& [name, b] : stats1) {
    const auto it = stats0.find(name);
    const std::uint64_t cyc = b.cycles - (it != stats0.end() ? it->second.cycles : 0);
    const std::uint64_t ovr = b.overruns - (it != stats0.end() ? it->second.overruns : 0);
    std::printf(
        "    %-22s cycles %7llu  overruns/10k %6.1f  wake latency (jitter) p50 %6.1f p99 %7.1f max %7.1f us  "
        "cycle time p99 %6.1f us%s\n",
        name.c_str(), static_cast<unsigned long long>(cyc),
        cyc ? 1e4 * static_cast<double>(ovr) / static_cast<double>(cyc) : 0.0,
        static_cast<double>(b.wake_latency.p50_ns) * 1e-3, static_cast<double>(b.wake_latency.p99_ns) * 1e-3,
        static_cast<double>(b.wake_latency.max_ns) * 1e-3, static_cast<double>(b.cycle_time.p99_ns) * 1e-3,
        b.realtime ? "" : "  (not realtime)");
  }
  std::printf("  CPU per process (stack):\n");
  print_cpu(pids, cpu0, cpu1, wall);
  std::printf("  CPU per process (bare chain, %llu states):\n",
              static_cast<unsigned long long>(chain_states_n));
  print_cpu(chain_pids, ccpu0, ccpu1, cwall);
  std::printf(
      "  (wake latency of focrt-can-transport = cycle jitter of the 1 kHz grid; of the data-triggered "
      "processes\n"
      "   = MotorStates publish -> their wake-up; stats since process start)\n");
  std::system(("rm -rf '" + dir + "'").c_str());
  return 0;
}
