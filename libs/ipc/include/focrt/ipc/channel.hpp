// Typed iceoryx channels for focrt's message types: one service per message type and robot,
// {"focrt", <robot>, <TopicName>[.<suffix>]}. Publishers never block (discard-oldest towards slow
// subscribers), so no reader can slow a writer. Subscribers choose their queue depth and count what they
// lose two ways: iceoryx's hasMissedData() (queue overflowed since the last check) and, exactly, gaps in the
// messages' own sequence numbers. Waiter wraps an iceoryx WaitSet for rt::DataTriggeredLoop.
//
// Topics that observers watch (message types with kObserverRingSlots) are also mirrored, by the publisher,
// into the topic's observer ring (observer_ring.hpp): observers read those instead of subscribing here, so
// no observer ever holds a queue or a chunk of an RT process's port.
//
// Create everything during configure (creation allocates and talks to RouDi); publish / take / wait are RT:
// no allocation, no locks beyond iceoryx's lock-free queues, no syscalls except the WaitSet's semaphore
// and the observer ring's futex wake.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "focrt/interfaces/messages.hpp"
#include "focrt/ipc/observer_ring.hpp"
#include "focrt/rt/status.hpp"
#include "iceoryx_posh/mepoo/chunk_settings.hpp"
#include "iceoryx_posh/popo/publisher.hpp"
#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"

namespace focrt::ipc {

inline constexpr const char* kServiceName = "focrt";

// The iceoryx service of a topic: {"focrt", robot, topic} or, with a suffix, {"focrt", robot, topic.suffix}.
iox::capro::ServiceDescription service_description(std::string_view robot, std::string_view topic,
                                                   std::string_view topic_suffix = "");

// The service description of message type T for `robot` (topic_suffix, if given, is appended after a
// dot: LoopStats uses one topic per process, "LoopStats.focrt-impedance").
template <class T>
iox::capro::ServiceDescription service_for(std::string_view robot, std::string_view topic_suffix = "") {
  return service_description(robot, interfaces::TopicName<T>::kValue, topic_suffix);
}

// Size of the shared-memory chunk one T occupies (iceoryx chunk header + payload, aligned): what RouDi's
// mempools in config/roudi.toml must provide.
template <class T>
std::uint32_t required_chunk_size() {
  auto settings = iox::mepoo::ChunkSettings::create(static_cast<std::uint32_t>(sizeof(T)),
                                                    static_cast<std::uint32_t>(alignof(T)));
  return settings.has_error() ? 0u : settings.value().requiredChunkSize();
}

struct PublisherOptions {
  std::uint64_t history_capacity = 0;  // samples a late subscriber may ask for
};

template <class T>
class Publisher {
  static_assert(interfaces::kIsShmMessage<T>);

 public:
  static rt::Result<Publisher> create(std::string_view robot, const PublisherOptions& options = {},
                                      std::string_view topic_suffix = "") {
    if (robot.empty()) return rt::Result<Publisher>::failure("publisher needs a robot name");
    iox::popo::PublisherOptions o;
    o.historyCapacity = options.history_capacity;
    o.subscriberTooSlowPolicy = iox::popo::ConsumerTooSlowPolicy::DISCARD_OLDEST_DATA;
    std::optional<RingWriter> ring;
    if constexpr (ObservedMessage<T>) {
      auto w = RingWriter::open(observer_ring_for<T>(robot, topic_suffix), ring_layout_for<T>());
      if (!w) return rt::Result<Publisher>::failure(w.error());
      ring.emplace(std::move(w.value()));
    }
    return Publisher(std::make_unique<iox::popo::Publisher<T>>(service_for<T>(robot, topic_suffix), o),
                     std::move(ring));
  }

  // RT: fills a loaned chunk in place with fill(T&) and publishes it (zero copy), after copying it into the
  // observer ring if T has one (and waking an observer asleep on the ring, after the publish). The chunk
  // starts value-initialised (T{}). Returns false, counted in loan_failures(), if no chunk was available
  // (then the observers see nothing either).
  template <class Fill>
  bool publish_with(Fill&& fill) noexcept {
    auto loaned = port_->loan();
    if (loaned.has_error()) {
      ++loan_failures_;
      return false;
    }
    auto& sample = loaned.value();
    fill(*sample.get());
    // The ring first (a copy of the chunk we still own), the wake of a sleeping observer, if one is owed,
    // only after the RT subscribers have the sample.
    const bool wake = ring_ && ring_->commit(sample.get(), sizeof(T));
    sample.publish();
    if (wake) ring_->wake();
    return true;
  }

  // RT: publishes a copy of msg.
  bool publish(const T& msg) noexcept {
    return publish_with([&msg](T& out) { out = msg; });
  }

  bool has_subscribers() const { return port_->hasSubscribers(); }
  std::uint64_t loan_failures() const { return loan_failures_; }

 private:
  Publisher(std::unique_ptr<iox::popo::Publisher<T>> port, std::optional<RingWriter> ring)
      : port_(std::move(port)), ring_(std::move(ring)) {}
  std::unique_ptr<iox::popo::Publisher<T>> port_;
  std::optional<RingWriter> ring_;
  std::uint64_t loan_failures_ = 0;
};

struct SubscriberOptions {
  // Samples queued for this subscriber; when full the publisher overwrites the oldest. RT consumers that
  // only want the newest sample use 1; a test's observer uses a deeper queue and counts its losses
  // (product observers read observer rings instead of subscribing).
  std::uint64_t queue_capacity = 1;
  std::uint64_t history_request = 0;  // samples of the publisher's history to receive on connect
};

template <class T>
class Subscriber {
  static_assert(interfaces::kIsShmMessage<T>);

 public:
  static rt::Result<Subscriber> create(std::string_view robot, const SubscriberOptions& options = {},
                                       std::string_view topic_suffix = "") {
    if (robot.empty()) return rt::Result<Subscriber>::failure("subscriber needs a robot name");
    if (options.queue_capacity == 0 || options.queue_capacity > iox::MAX_SUBSCRIBER_QUEUE_CAPACITY) {
      return rt::Result<Subscriber>::failure("subscriber queue capacity must be 1.." +
                                             std::to_string(iox::MAX_SUBSCRIBER_QUEUE_CAPACITY));
    }
    iox::popo::SubscriberOptions o;
    o.queueCapacity = options.queue_capacity;
    o.historyRequest = options.history_request;
    o.queueFullPolicy = iox::popo::QueueFullPolicy::DISCARD_OLDEST_DATA;
    return Subscriber(std::make_unique<iox::popo::Subscriber<T>>(service_for<T>(robot, topic_suffix), o));
  }

  // RT: visits the oldest queued sample in place with f(const T&) (zero copy) and releases it. Samples of
  // another layout version are dropped and counted. Returns false when nothing was queued.
  template <class F>
  bool take_with(F&& f) noexcept {
    note_missed_data();
    while (true) {
      auto taken = port_->take();
      if (taken.has_error()) return false;
      const T& msg = *taken.value().get();
      if (msg.version != T::kVersion) {
        ++version_mismatches_;
        continue;
      }
      note_sequence(msg);
      f(msg);
      return true;
    }
  }

  // RT: copies the oldest queued sample into out.
  bool take(T& out) noexcept {
    return take_with([&out](const T& msg) { out = msg; });
  }

  // RT: drains the queue, leaving the newest sample in out. Returns how many samples were taken (0: none).
  std::uint32_t take_latest(T& out) noexcept {
    std::uint32_t n = 0;
    while (take(out)) ++n;
    return n;
  }

  bool has_data() const { return port_->hasData(); }
  // Times iceoryx reported that the queue overflowed (samples were overwritten) since the last take.
  std::uint64_t missed_data_events() const { return missed_data_events_; }
  // Samples lost according to the messages' sequence numbers (exact for a single publisher).
  std::uint64_t sequence_gaps() const { return sequence_gaps_; }
  std::uint64_t version_mismatches() const { return version_mismatches_; }
  std::uint64_t last_seq() const { return last_seq_; }

  iox::popo::Subscriber<T>& port() { return *port_; }

 private:
  explicit Subscriber(std::unique_ptr<iox::popo::Subscriber<T>> port) : port_(std::move(port)) {}

  void note_missed_data() noexcept {
    if (port_->hasMissedData()) ++missed_data_events_;
  }
  void note_sequence(const T& msg) noexcept {
    if (have_seq_ && msg.seq > last_seq_ + 1) sequence_gaps_ += msg.seq - last_seq_ - 1;
    last_seq_ = msg.seq;
    have_seq_ = true;
  }

  std::unique_ptr<iox::popo::Subscriber<T>> port_;
  std::uint64_t missed_data_events_ = 0;
  std::uint64_t sequence_gaps_ = 0;
  std::uint64_t version_mismatches_ = 0;
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;
};

// Blocks an RT loop until one of its attached subscribers has data (iceoryx WaitSet, state-based: it keeps
// reporting data until the queue is drained). Satisfies rt::Waiter.
class Waiter {
 public:
  static rt::Result<Waiter> create() { return Waiter(std::make_unique<iox::popo::WaitSet<>>()); }

  template <class T>
  rt::Status attach(Subscriber<T>& subscriber) {
    auto r = waitset_->attachState(subscriber.port(), iox::popo::SubscriberState::HAS_DATA);
    if (r.has_error()) return rt::Status::failure("cannot attach the subscriber to the WaitSet (full?)");
    return rt::Status::success();
  }

  // RT: true when an attached subscriber has data, false on timeout.
  bool wait_for_ns(std::int64_t timeout_ns) noexcept {
    if (timeout_ns < 0) timeout_ns = 0;
    const auto notifications =
        waitset_->timedWait(iox::units::Duration::fromNanoseconds(static_cast<std::uint64_t>(timeout_ns)));
    return !notifications.empty();
  }

  std::uint64_t attachments() const { return waitset_->size(); }

 private:
  explicit Waiter(std::unique_ptr<iox::popo::WaitSet<>> ws) : waitset_(std::move(ws)) {}
  std::unique_ptr<iox::popo::WaitSet<>> waitset_;
};

}  // namespace focrt::ipc
