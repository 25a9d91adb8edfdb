// Typed RAII DDS writer and reader over one topic. Writer<T>::write never throws and never waits longer
// than the topic's max_blocking_time (keep-last writers do not wait at all); it returns a Status the
// caller counts. Reader<T> takes samples on loan (no copy, no allocation by the caller) and waits on a
// waitset with a read condition. Creation can fail, so it goes through create(). An endpoint must not
// outlive the Participant it was created from.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "dds/dds.h"
#include "focrt/telemetry/participant.hpp"
#include "focrt/telemetry/qos.hpp"
#include "focrt/telemetry/status.hpp"
#include "focrt/telemetry/topics.hpp"

namespace focrt::telemetry {

namespace detail {
// Creates topic + writer (is_writer) or topic + reader; on failure deletes what was made and returns false.
bool create_endpoint(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                     const std::string& topic_name, const QosSpec& spec, bool is_writer, dds_entity_t* topic,
                     dds_entity_t* endpoint, std::string* error);
void delete_entity(dds_entity_t* entity) noexcept;
}  // namespace detail

class EndpointBase {
 public:
  EndpointBase(EndpointBase&& other) noexcept
      : topic_(std::exchange(other.topic_, 0)), endpoint_(std::exchange(other.endpoint_, 0)) {}
  EndpointBase& operator=(EndpointBase&& other) noexcept {
    if (this != &other) {
      release();
      topic_ = std::exchange(other.topic_, 0);
      endpoint_ = std::exchange(other.endpoint_, 0);
    }
    return *this;
  }
  EndpointBase(const EndpointBase&) = delete;
  EndpointBase& operator=(const EndpointBase&) = delete;
  ~EndpointBase() { release(); }

  [[nodiscard]] dds_entity_t handle() const noexcept { return endpoint_; }
  [[nodiscard]] dds_entity_t topic() const noexcept { return topic_; }

 protected:
  EndpointBase(dds_entity_t topic, dds_entity_t endpoint) noexcept : topic_(topic), endpoint_(endpoint) {}
  // The topic and the writer (is_writer) or reader of sample type T; nullopt when either cannot be made.
  template <class T>
  static std::optional<std::pair<dds_entity_t, dds_entity_t>> create_entities(const Participant& participant,
                                                                              const std::string& topic_name,
                                                                              const QosSpec& spec,
                                                                              bool is_writer,
                                                                              std::string* error) {
    dds_entity_t topic = 0;
    dds_entity_t endpoint = 0;
    if (!detail::create_endpoint(participant.handle(), DdsType<T>::desc(), topic_name, spec, is_writer,
                                 &topic, &endpoint, error)) {
      return std::nullopt;
    }
    return std::pair{topic, endpoint};
  }

  void release() noexcept {
    detail::delete_entity(&endpoint_);
    detail::delete_entity(&topic_);
  }

  dds_entity_t topic_ = 0;
  dds_entity_t endpoint_ = 0;
};

template <class T>
class Writer : public EndpointBase {
 public:
  [[nodiscard]] static std::optional<Writer> create(const Participant& participant,
                                                    const std::string& topic_name, const QosSpec& spec,
                                                    std::string* error = nullptr) {
    const auto entities = create_entities<T>(participant, topic_name, spec, true, error);
    if (!entities) return std::nullopt;
    return Writer(entities->first, entities->second);
  }

  // Publishes one sample. Non-blocking for keep-last topics; never throws.
  [[nodiscard]] Status write(const T& sample) noexcept {
    return status_from_dds(dds_write(endpoint_, &sample));
  }

  [[nodiscard]] std::uint32_t matched_readers() const noexcept {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(endpoint_, &st) < 0) return 0;
    return st.current_count;
  }

  // Waits (polling every millisecond) until at least `count` readers match; false on timeout.
  [[nodiscard]] bool wait_for_readers(std::uint32_t count, std::int64_t timeout_ns) const noexcept {
    const dds_time_t deadline = dds_time() + timeout_ns;
    while (matched_readers() < count) {
      if (dds_time() > deadline) return false;
      dds_sleepfor(DDS_MSECS(1));
    }
    return true;
  }

 private:
  Writer(dds_entity_t topic, dds_entity_t writer) noexcept : EndpointBase(topic, writer) {}
};

template <class T>
class Reader : public EndpointBase {
 public:
  [[nodiscard]] static std::optional<Reader> create(const Participant& participant,
                                                    const std::string& topic_name, const QosSpec& spec,
                                                    std::string* error = nullptr) {
    const auto entities = create_entities<T>(participant, topic_name, spec, false, error);
    if (!entities) return std::nullopt;
    const dds_entity_t reader = entities->second;
    Reader r(entities->first, reader);
    r.waitset_ = dds_create_waitset(participant.handle());
    r.condition_ = dds_create_readcondition(reader, DDS_ANY_STATE);
    if (r.waitset_ < 0 || r.condition_ < 0 || dds_waitset_attach(r.waitset_, r.condition_, 0) < 0) {
      if (error) *error = "cannot create the reader's waitset";
      return std::nullopt;
    }
    return r;
  }

  Reader(Reader&& other) noexcept
      : EndpointBase(std::move(other)),
        waitset_(std::exchange(other.waitset_, 0)),
        condition_(std::exchange(other.condition_, 0)) {}
  Reader& operator=(Reader&& other) noexcept {
    if (this != &other) {
      release_wait();
      EndpointBase::operator=(std::move(other));
      waitset_ = std::exchange(other.waitset_, 0);
      condition_ = std::exchange(other.condition_, 0);
    }
    return *this;
  }
  ~Reader() { release_wait(); }

  // Blocks until data is available or `timeout_ns` passes: kOk or kTimeout.
  [[nodiscard]] Status wait(std::int64_t timeout_ns) noexcept {
    const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, timeout_ns);
    if (n < 0) return status_from_dds(n);
    return n > 0 ? Status::kOk : Status::kTimeout;
  }

  // Takes up to kBatch samples on loan and calls fn(const T&, const dds_sample_info_t&) for each valid one.
  // Returns the number of valid samples handed to fn (0 if none), or a negative on error.
  template <class Fn>
  int take_each(Fn&& fn) noexcept {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(endpoint_, samples, infos, kBatch, kBatch);
    if (n <= 0) return n;
    int valid = 0;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        fn(*static_cast<const T*>(samples[i]), infos[i]);
        ++valid;
      }
    }
    (void)dds_return_loan(endpoint_, samples, n);
    return valid;
  }

  static constexpr std::uint32_t kBatch = 64;

 private:
  Reader(dds_entity_t topic, dds_entity_t reader) noexcept : EndpointBase(topic, reader) {}
  void release_wait() noexcept {
    detail::delete_entity(&condition_);
    detail::delete_entity(&waitset_);
  }

  dds_entity_t waitset_ = 0;
  dds_entity_t condition_ = 0;
};

}  // namespace focrt::telemetry
