// A DDS domain participant created from a DdsConfig. Owns the Cyclone participant (and the domain, for the
// first participant of a domain id in this process) and deletes them on destruction, which also deletes
// every topic, reader and writer created under it. Construction can fail (bad config, no interface), so it
// goes through create(). It must never be shared across domain ids: one Participant per domain.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "dds/dds.h"
#include "focrt/telemetry/dds_config.hpp"

namespace focrt::telemetry {

class Participant {
 public:
  // On failure returns nullopt and, if `error` is given, writes a one-line reason into it.
  [[nodiscard]] static std::optional<Participant> create(const DdsConfig& config,
                                                         std::string* error = nullptr);

  Participant(Participant&& other) noexcept;
  Participant& operator=(Participant&& other) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_; }
  [[nodiscard]] std::uint32_t domain_id() const noexcept { return domain_id_; }

 private:
  Participant(dds_entity_t participant, std::uint32_t domain_id) noexcept
      : participant_(participant), domain_id_(domain_id) {}
  void release() noexcept;

  dds_entity_t participant_ = 0;
  std::uint32_t domain_id_ = 0;
};

}  // namespace focrt::telemetry
