// Port declarations: what one process publishes, subscribes to and observes, written once in that
// process's <process>_ports.hpp (beside its main in apps/) with the message type, the topic suffix, the
// queue capacity or history depth and whether the RT loop uses the port. The process creates its iceoryx
// ports and observer readers from those declarations (create_publisher, create_subscriber, observe), the
// tests that talk to a process take the topic and type from the same declarations (subscribe_to: a test's
// own deeper queue on a process's publication), and tests/unit/ipc/port_graph_test.cpp checks the whole
// graph (one publisher per subscription, matching types, depths within iceoryx's limits) and the port
// table in docs/host-stack.md against them.
//
// Every declaration is constexpr; PortInfo is the type-erased row the graph test and the table use.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/channel.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/rt/status.hpp"

namespace focrt::ipc {

// When a port exists (the process itself exists or not as focrt launch decides: docs/host-stack.md).
enum class PortCondition : std::uint8_t {
  kAlways,
  kSetpointsEnabled,  // the deployment's telemetry.setpoints_enabled
  kSimulatedBus,      // a bus of the deployment is simulated (so focrt-motor-sim runs)
};

// What a PortCondition is evaluated against (from the deployment).
struct PortContext {
  bool setpoints_enabled = false;
  bool simulated_bus = false;
};

constexpr bool port_exists(PortCondition when, const PortContext& c) {
  switch (when) {
    case PortCondition::kAlways:
      return true;
    case PortCondition::kSetpointsEnabled:
      return c.setpoints_enabled;
    case PortCondition::kSimulatedBus:
      return c.simulated_bus;
  }
  return false;
}

// A topic the process publishes on {"focrt", robot, TopicName<T>[.suffix]}; for a message type with an
// observer ring (kObserverRingSlots) the publisher also writes that ring.
template <class T>
struct PublisherPort {
  using Message = T;
  std::string_view suffix{};
  std::uint64_t history_capacity = 0;  // samples a late subscriber may ask for
  bool rt = true;                      // published from the RT loop
  PortCondition when = PortCondition::kAlways;
};

// A topic the process subscribes to through iceoryx, with its own queue.
template <class T>
struct SubscriberPort {
  using Message = T;
  std::string_view suffix{};
  std::uint64_t queue_capacity = 1;   // 1: the newest sample only
  std::uint64_t history_request = 0;  // samples of the publisher's history to receive on connect
  bool wakes = false;                 // attached to the process's WaitSet: its data wakes the loop
  bool rt = true;                     // taken in the RT loop
  PortCondition when = PortCondition::kAlways;
};

// A topic the process reads from its publisher's observer ring (never an iceoryx port of the writer).
template <ObservedMessage T>
struct ObserverPort {
  using Message = T;
  std::string_view suffix{};
  std::uint32_t backlog = 0;  // samples already in the ring read on attach (0: only new ones)
  PortCondition when = PortCondition::kAlways;
};

enum class PortDirection : std::uint8_t { kPublish, kSubscribe, kObserve };

// Identity of a message type, comparable across headers (the address of one object per type).
template <class T>
struct MessageTypeTag {
  static constexpr char kId = 0;
};

// One port, type-erased: one row of the port graph and of the table in docs/host-stack.md.
struct PortInfo {
  PortDirection direction = PortDirection::kPublish;
  std::string_view topic;   // TopicName<T>: the message type's topic, also the type's name
  std::string_view suffix;  // "" or the part after the dot in the service's last element
  const void* type = nullptr;
  std::uint32_t payload_bytes = 0;
  std::uint32_t version = 0;
  std::uint32_t ring_slots = 0;  // the type's observer ring (0: none)
  std::uint64_t depth = 0;       // history capacity (publish), queue capacity (subscribe), backlog (observe)
  std::uint64_t history_request = 0;  // subscribe only
  bool wakes = false;
  bool rt = false;
  PortCondition when = PortCondition::kAlways;
};

namespace detail {
template <class T>
constexpr std::uint32_t ring_slots_of() {
  if constexpr (ObservedMessage<T>) {
    return T::kObserverRingSlots;
  } else {
    return 0;
  }
}
template <class T>
constexpr PortInfo info_base(PortDirection direction, std::string_view suffix) {
  PortInfo i;
  i.direction = direction;
  i.topic = interfaces::TopicName<T>::kValue;
  i.suffix = suffix;
  i.type = &MessageTypeTag<T>::kId;
  i.payload_bytes = static_cast<std::uint32_t>(sizeof(T));
  i.version = T::kVersion;
  i.ring_slots = ring_slots_of<T>();
  return i;
}
}  // namespace detail

template <class T>
constexpr PortInfo port_info(const PublisherPort<T>& p) {
  PortInfo i = detail::info_base<T>(PortDirection::kPublish, p.suffix);
  i.depth = p.history_capacity;
  i.rt = p.rt;
  i.when = p.when;
  return i;
}

template <class T>
constexpr PortInfo port_info(const SubscriberPort<T>& p) {
  PortInfo i = detail::info_base<T>(PortDirection::kSubscribe, p.suffix);
  i.depth = p.queue_capacity;
  i.history_request = p.history_request;
  i.wakes = p.wakes;
  i.rt = p.rt;
  i.when = p.when;
  return i;
}

template <class T>
constexpr PortInfo port_info(const ObserverPort<T>& p) {
  PortInfo i = detail::info_base<T>(PortDirection::kObserve, p.suffix);
  i.depth = p.backlog;
  i.when = p.when;
  return i;
}

// The ports of one process, for the graph test and the docs table.
struct ProcessPorts {
  std::string_view process;
  const PortInfo* ports = nullptr;
  std::size_t count = 0;
};

template <std::size_t N>
constexpr ProcessPorts process_ports(std::string_view process, const std::array<PortInfo, N>& ports) {
  return ProcessPorts{process, ports.data(), N};
}

// ---- creation (configure: allocates and talks to RouDi)

template <class T>
rt::Result<Publisher<T>> create_publisher(std::string_view robot, const PublisherPort<T>& p) {
  return Publisher<T>::create(robot, PublisherOptions{.history_capacity = p.history_capacity}, p.suffix);
}

template <class T>
rt::Result<Subscriber<T>> create_subscriber(std::string_view robot, const SubscriberPort<T>& p) {
  return Subscriber<T>::create(
      robot, SubscriberOptions{.queue_capacity = p.queue_capacity, .history_request = p.history_request},
      p.suffix);
}

// Attaches the subscriber to the WaitSet when its declaration says its data wakes the loop.
template <class T>
rt::Status attach_if_wakes(Waiter& waiter, Subscriber<T>& subscriber, const SubscriberPort<T>& p) {
  if (!p.wakes) return rt::Status::success();
  return waiter.attach(subscriber);
}

template <ObservedMessage T>
ObserverReader<T> observe(std::string_view robot, const ObserverPort<T>& p) {
  return ObserverReader<T>(robot, p.suffix, p.backlog);
}

// A subscriber of a process's publication with the caller's own queue (tests and tools that count every
// sample use a deep one).
template <class T>
rt::Result<Subscriber<T>> subscribe_to(std::string_view robot, const PublisherPort<T>& p,
                                       const SubscriberOptions& options) {
  return Subscriber<T>::create(robot, options, p.suffix);
}

// A reader of a process's publication through its observer ring.
template <ObservedMessage T>
ObserverReader<T> observe(std::string_view robot, const PublisherPort<T>& p, std::uint32_t backlog = 0) {
  return ObserverReader<T>(robot, p.suffix, backlog);
}

}  // namespace focrt::ipc
