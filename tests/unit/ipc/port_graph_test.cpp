// The host stack's port graph, from the processes' own declarations (apps/*/<process>_ports.hpp): in
// every combination of processes and options focrt launch can start, each subscription and each observed
// ring has exactly one publisher, of the same message type; no topic has two publishers; queue and history
// depths are within iceoryx's limits; every process of the process table declares its ports; and the port
// table in docs/host-stack.md is the one these declarations give. The checker itself is shown to catch
// each kind of fault on small broken graphs. No RouDi needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "can_transport_ports.hpp"
#include "focrt/ipc/ports.hpp"
#include "focrt/rt/process_table.hpp"
#include "iceoryx_posh/iceoryx_posh_types.hpp"
#include "impedance_ports.hpp"
#include "motor_sim_ports.hpp"
#include "supervisor_ports.hpp"
#include "telemetry_ports.hpp"

namespace focrt::ipc {
namespace {

// Which processes run (focrt launch, docs/host-stack.md): transport, supervisor and impedance always,
// focrt-motor-sim when a bus is simulated, focrt-telemetry when telemetry.enabled.
enum class Presence { kAlways, kSimulatedBus, kTelemetryEnabled };

struct Process {
  ProcessPorts ports;
  Presence presence;
};

struct Options {
  bool simulated_bus = false;
  bool telemetry = false;
  bool setpoints = false;
};

std::vector<Process> stack() {
  return {
      {process_ports(can_transport_ports::kProcess, can_transport_ports::kPorts), Presence::kAlways},
      {process_ports(supervisor_ports::kProcess, supervisor_ports::kPorts), Presence::kAlways},
      {process_ports(impedance_ports::kProcess, impedance_ports::kPorts), Presence::kAlways},
      {process_ports(motor_sim_ports::kProcess, motor_sim_ports::kPorts), Presence::kSimulatedBus},
      {process_ports(telemetry_ports::kProcess, telemetry_ports::kPorts), Presence::kTelemetryEnabled},
  };
}

bool runs(const Process& p, const Options& o) {
  switch (p.presence) {
    case Presence::kAlways:
      return true;
    case Presence::kSimulatedBus:
      return o.simulated_bus;
    case Presence::kTelemetryEnabled:
      return o.telemetry;
  }
  return false;
}

bool exists(const PortInfo& port, const Options& o) {
  return port_exists(port.when,
                     PortContext{.setpoints_enabled = o.setpoints, .simulated_bus = o.simulated_bus});
}

std::string service(const PortInfo& p) {
  return p.suffix.empty() ? std::string(p.topic) : std::string(p.topic) + "." + std::string(p.suffix);
}

struct ActivePort {
  std::string_view process;
  const PortInfo* port;
};

std::string describe(const Options& o) {
  std::ostringstream s;
  s << "(simulated bus " << o.simulated_bus << ", telemetry " << o.telemetry << ", setpoints " << o.setpoints
    << ")";
  return s.str();
}

// Every problem of the graph the given processes form with options o, one line each.
std::vector<std::string> graph_problems(const std::vector<Process>& processes, const Options& o) {
  std::vector<ActivePort> active;
  for (const Process& p : processes) {
    if (!runs(p, o)) continue;
    for (std::size_t i = 0; i < p.ports.count; ++i) {
      if (exists(p.ports.ports[i], o)) active.push_back({p.ports.process, &p.ports.ports[i]});
    }
  }
  std::vector<std::string> problems;
  auto problem = [&](std::string_view process, const PortInfo& port, const std::string& what) {
    problems.push_back(std::string(process) + " " + service(port) + ": " + what + " " + describe(o));
  };
  for (std::size_t i = 0; i < active.size(); ++i) {
    const ActivePort& a = active[i];
    const PortInfo& port = *a.port;
    if (port.direction == PortDirection::kPublish) {
      if (port.depth > iox::MAX_PUBLISHER_HISTORY) {
        problem(a.process, port,
                "history " + std::to_string(port.depth) + " beyond iceoryx's " +
                    std::to_string(iox::MAX_PUBLISHER_HISTORY));
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (active[j].port->direction == PortDirection::kPublish &&
            service(*active[j].port) == service(port)) {
          problem(a.process, port, "also published by " + std::string(active[j].process));
        }
      }
      continue;
    }
    if (port.direction == PortDirection::kSubscribe &&
        (port.depth == 0 || port.depth > iox::MAX_SUBSCRIBER_QUEUE_CAPACITY)) {
      problem(a.process, port,
              "queue " + std::to_string(port.depth) + " outside iceoryx's 1.." +
                  std::to_string(iox::MAX_SUBSCRIBER_QUEUE_CAPACITY));
    }
    std::vector<ActivePort> publishers;
    for (const ActivePort& b : active) {
      if (b.port->direction == PortDirection::kPublish && service(*b.port) == service(port))
        publishers.push_back(b);
    }
    if (publishers.size() != 1) {
      problem(a.process, port, std::to_string(publishers.size()) + " publishers (want exactly 1)");
      continue;
    }
    const PortInfo& pub = *publishers.front().port;
    const std::string from = " from " + std::string(publishers.front().process);
    if (pub.type != port.type || pub.payload_bytes != port.payload_bytes || pub.version != port.version) {
      problem(a.process, port, "message type differs from the publisher's" + from);
    }
    if (port.direction == PortDirection::kSubscribe && port.history_request > pub.depth) {
      problem(a.process, port,
              "asks for " + std::to_string(port.history_request) +
                  " samples of history, the publisher keeps " + std::to_string(pub.depth) + from);
    }
    if (port.direction == PortDirection::kSubscribe && port.history_request > port.depth) {
      problem(a.process, port, "history request beyond its own queue");
    }
    if (port.direction == PortDirection::kObserve && (pub.ring_slots == 0 || port.depth > pub.ring_slots)) {
      problem(a.process, port,
              "reads " + std::to_string(port.depth) + " samples back from a ring of " +
                  std::to_string(pub.ring_slots) + from);
    }
  }
  return problems;
}

std::vector<Options> launchable() {
  std::vector<Options> all;
  for (int sim = 0; sim < 2; ++sim) {
    for (int tel = 0; tel < 2; ++tel) {
      for (int sp = 0; sp < 2; ++sp) {
        // Setpoints arrive only through focrt-telemetry: enabled without it, nothing feeds the supervisor's
        // raw setpoint subscription (it stays empty, which is harmless), so that combination is not a
        // graph to check.
        if (sp && !tel) continue;
        all.push_back({sim != 0, tel != 0, sp != 0});
      }
    }
  }
  return all;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

TEST(PortGraph, EverySubscriptionHasExactlyOnePublisherOfItsTypeInEveryLaunchableStack) {
  const auto processes = stack();
  for (const Options& o : launchable()) {
    const auto problems = graph_problems(processes, o);
    EXPECT_TRUE(problems.empty()) << join(problems);
  }
}

TEST(PortGraph, EveryProcessOfTheProcessTableDeclaresItsPortsAndNamesItsLoopStatsAfterItself) {
  const auto processes = stack();
  for (const rt::ProcessRtSpec& spec : rt::kProcessTable) {
    if (spec.name == "iox-roudi") continue;
    const bool declared = std::any_of(processes.begin(), processes.end(),
                                      [&](const Process& p) { return p.ports.process == spec.name; });
    EXPECT_TRUE(declared) << spec.name << " has no <process>_ports.hpp in this test";
  }
  for (const Process& p : processes) {
    EXPECT_TRUE(rt::find_process_rt(p.ports.process).has_value()) << p.ports.process;
    for (std::size_t i = 0; i < p.ports.count; ++i) {
      const PortInfo& port = p.ports.ports[i];
      if (port.direction == PortDirection::kPublish &&
          port.topic == interfaces::TopicName<interfaces::LoopStats>::kValue) {
        EXPECT_EQ(port.suffix, p.ports.process);
      }
    }
  }
}

TEST(PortGraph, TelemetryObservesEveryLoopStatsPublished) {
  const auto processes = stack();
  std::vector<std::string> observed;
  for (const auto& port : telemetry_ports::kPorts) {
    if (port.direction == PortDirection::kObserve) observed.push_back(service(port));
  }
  for (const Process& p : processes) {
    for (std::size_t i = 0; i < p.ports.count; ++i) {
      const PortInfo& port = p.ports.ports[i];
      if (port.direction != PortDirection::kPublish ||
          port.topic != interfaces::TopicName<interfaces::LoopStats>::kValue) {
        continue;
      }
      EXPECT_NE(std::find(observed.begin(), observed.end(), service(port)), observed.end())
          << service(port) << " never reaches DDS";
    }
  }
}

// SimTruth is the simulator's ground truth for tests and figures: no process of the stack may read it (a
// controller that did would be cheating).
TEST(PortGraph, NoProcessReadsTheSimulatorsTruth) {
  for (const Process& p : stack()) {
    for (std::size_t i = 0; i < p.ports.count; ++i) {
      const PortInfo& port = p.ports.ports[i];
      if (port.direction != PortDirection::kPublish) {
        EXPECT_NE(port.type, &MessageTypeTag<sim::SimTruth>::kId) << p.ports.process << " reads SimTruth";
      }
    }
  }
}

// The processes create their ports only from their headers: no iceoryx port, observer reader or depth is
// written out anywhere else in apps/.
TEST(PortGraph, NoPortIsCreatedInAppsOutsideTheDeclarations) {
  const std::regex made_here(
      R"((Subscriber|Publisher)<[^>]*>::create|ObserverReader<[^>]+>\s+\w+\s*[({]|queue_capacity\s*=|history_capacity\s*=)");
  std::size_t sources = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(std::string(FOCRT_APPS_SOURCE_DIR))) {
    const std::string path = entry.path().string();
    const bool source = path.ends_with(".cpp") || path.ends_with(".hpp");
    if (!entry.is_regular_file() || !source || path.ends_with("_ports.hpp")) continue;
    ++sources;
    std::ifstream in(path);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      EXPECT_FALSE(std::regex_search(line, made_here)) << path << ":" << n << ": " << line;
    }
  }
  EXPECT_GT(sources, 5u);
}

// ---- the checker catches each fault

struct Decoy {  // another message type that claims MotorStates' topic
  static constexpr std::uint32_t kVersion = 1;
  std::uint32_t version = kVersion;
  std::uint64_t seq = 0;
};

}  // namespace
}  // namespace focrt::ipc

template <>
struct focrt::interfaces::TopicName<focrt::ipc::Decoy> {
  static constexpr const char* kValue = "MotorStates";
};

namespace focrt::ipc {
namespace {

constexpr PublisherPort<interfaces::MotorStates> kStatesOut{};
constexpr SubscriberPort<interfaces::MotorStates> kStatesIn{.queue_capacity = 1};
constexpr std::array kWriter{port_info(kStatesOut)};
constexpr std::array kReader{port_info(kStatesIn)};
constexpr std::array kNone = std::array<PortInfo, 0>{};

std::vector<std::string> problems_of(const std::vector<Process>& processes) {
  return graph_problems(processes, Options{true, true, true});
}

TEST(PortGraphChecker, AcceptsOnePublisherAndOneSubscriberOfTheSameType) {
  EXPECT_TRUE(problems_of({{process_ports("w", kWriter), Presence::kAlways},
                           {process_ports("r", kReader), Presence::kAlways}})
                  .empty());
}

TEST(PortGraphChecker, ReportsASubscriptionNobodyPublishes) {
  const auto p = problems_of(
      {{process_ports("w", kNone), Presence::kAlways}, {process_ports("r", kReader), Presence::kAlways}});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("r MotorStates: 0 publishers"), std::string::npos) << p[0];
}

TEST(PortGraphChecker, ReportsAPublisherThatIsNotRunning) {
  const auto p = graph_problems({{process_ports("w", kWriter), Presence::kSimulatedBus},
                                 {process_ports("r", kReader), Presence::kAlways}},
                                Options{false, false, false});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("0 publishers"), std::string::npos) << p[0];
}

TEST(PortGraphChecker, ReportsTwoPublishersOfOneTopic) {
  const auto p = problems_of({{process_ports("a", kWriter), Presence::kAlways},
                              {process_ports("b", kWriter), Presence::kAlways},
                              {process_ports("r", kReader), Presence::kAlways}});
  ASSERT_EQ(p.size(), 2u) << join(p);
  EXPECT_NE(join(p).find("b MotorStates: also published by a"), std::string::npos) << join(p);
  EXPECT_NE(join(p).find("r MotorStates: 2 publishers"), std::string::npos) << join(p);
}

TEST(PortGraphChecker, ReportsAMessageTypeMismatch) {
  constexpr PublisherPort<Decoy> decoy{};
  constexpr std::array writer{port_info(decoy)};
  const auto p = problems_of(
      {{process_ports("w", writer), Presence::kAlways}, {process_ports("r", kReader), Presence::kAlways}});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("message type differs from the publisher's from w"), std::string::npos) << p[0];
}

TEST(PortGraphChecker, ReportsDepthsBeyondIceoryxAndHistoryThePublisherDoesNotKeep) {
  constexpr PublisherPort<interfaces::MotorStates> deep_history{.history_capacity =
                                                                    iox::MAX_PUBLISHER_HISTORY + 1};
  constexpr SubscriberPort<interfaces::MotorStates> deep_queue{.queue_capacity =
                                                                   iox::MAX_SUBSCRIBER_QUEUE_CAPACITY + 1};
  constexpr SubscriberPort<interfaces::MotorStates> wants_history{.queue_capacity = 4, .history_request = 2};
  constexpr std::array w1{port_info(deep_history)};
  constexpr std::array r1{port_info(deep_queue)};
  constexpr std::array r2{port_info(wants_history)};
  EXPECT_NE(join(problems_of({{process_ports("w", w1), Presence::kAlways}})).find("beyond iceoryx's"),
            std::string::npos);
  EXPECT_NE(join(problems_of({{process_ports("w", kWriter), Presence::kAlways},
                              {process_ports("r", r1), Presence::kAlways}}))
                .find("outside iceoryx's"),
            std::string::npos);
  EXPECT_NE(join(problems_of({{process_ports("w", kWriter), Presence::kAlways},
                              {process_ports("r", r2), Presence::kAlways}}))
                .find("asks for 2 samples of history, the publisher keeps 0"),
            std::string::npos);
}

TEST(PortGraphChecker, ReportsAnObserverReadingMoreThanTheRingHolds) {
  constexpr ObserverPort<interfaces::MotorStates> greedy{.backlog =
                                                             interfaces::MotorStates::kObserverRingSlots + 1};
  constexpr std::array r{port_info(greedy)};
  const auto p = problems_of(
      {{process_ports("w", kWriter), Presence::kAlways}, {process_ports("r", r), Presence::kAlways}});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("samples back from a ring of"), std::string::npos) << p[0];
}

// ---- the table in docs/host-stack.md

std::string depth_text(const PortInfo& p) {
  switch (p.direction) {
    case PortDirection::kPublish:
      return "history " + std::to_string(p.depth) +
             (p.ring_slots ? ", observer ring " + std::to_string(p.ring_slots) : std::string());
    case PortDirection::kSubscribe:
      return "queue " + std::to_string(p.depth) +
             (p.history_request ? ", history " + std::to_string(p.history_request) : std::string()) +
             (p.wakes ? ", wakes the loop" : "");
    case PortDirection::kObserve:
      return p.depth ? "reads " + std::to_string(p.depth) + " back" : "new samples";
  }
  return "";
}

std::string port_table(const std::vector<Process>& processes) {
  std::string t =
      "| process | port | topic `{\"focrt\", robot, …}` | message | depth | RT loop | exists |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const Process& p : processes) {
    for (std::size_t i = 0; i < p.ports.count; ++i) {
      const PortInfo& port = p.ports.ports[i];
      const char* dir = port.direction == PortDirection::kPublish     ? "publishes"
                        : port.direction == PortDirection::kSubscribe ? "subscribes"
                                                                      : "observes (ring)";
      const char* rt = port.direction == PortDirection::kObserve ? "—" : (port.rt ? "yes" : "no");
      const char* when = port.when == PortCondition::kAlways             ? "always"
                         : port.when == PortCondition::kSetpointsEnabled ? "setpoints enabled"
                                                                         : "a bus is simulated";
      t += "| " + std::string(p.ports.process) + " | " + dir + " | `" + service(port) + "` | " +
           std::string(port.topic) + " | " + depth_text(port) + " | " + rt + " | " + when + " |\n";
    }
  }
  return t;
}

// FOCRT_WRITE_PORTS_TABLE=1 test_ipc_port_graph --gtest_filter=PortGraph.DocTable* writes the table into
// docs/host-stack.md instead of comparing (after a header changed).
TEST(PortGraph, DocTableEqualsTheHeaders) {
  const std::string path = std::string(FOCRT_DOCS_DIR) + "/host-stack.md";
  std::string doc;
  {
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    doc.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string begin = "<!-- ports table: generated from apps/*/<process>_ports.hpp -->\n";
  const std::string end = "<!-- end of ports table -->";
  const auto b = doc.find(begin);
  const auto e = doc.find(end);
  const std::string want = port_table(stack());
  ASSERT_NE(b, std::string::npos) << path << " has no ports table; paste this between\n"
                                  << begin << want << end;
  ASSERT_NE(e, std::string::npos) << path << ": no '" << end << "'";
  ASSERT_LT(b, e) << path;
  const std::string have = doc.substr(b + begin.size(), e - b - begin.size());
  if (const char* w = std::getenv("FOCRT_WRITE_PORTS_TABLE"); w != nullptr && std::string(w) == "1") {
    std::ofstream(path) << doc.substr(0, b + begin.size()) << want << doc.substr(e);
    return;
  }
  EXPECT_EQ(have, want) << path << ": the ports table differs from the headers; the table they give:\n"
                        << want << "(or run with FOCRT_WRITE_PORTS_TABLE=1)";
}

}  // namespace
}  // namespace focrt::ipc
