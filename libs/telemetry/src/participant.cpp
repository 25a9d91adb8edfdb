#include "focrt/telemetry/participant.hpp"

#include <map>
#include <mutex>
#include <utility>

namespace focrt::telemetry {
namespace {

// Cyclone allows one explicitly configured domain per domain id per process; several Participants of the
// same id (a test that publishes and subscribes in one process) share it. The last one out deletes it.
struct DomainRef {
  dds_entity_t domain = 0;
  int users = 0;
};
std::mutex g_domains_mutex;
std::map<std::uint32_t, DomainRef>& domains() {
  static std::map<std::uint32_t, DomainRef> d;
  return d;
}

}  // namespace

std::optional<Participant> Participant::create(const DdsConfig& config, std::string* error) {
  std::lock_guard lock(g_domains_mutex);
  auto& ref = domains()[config.domain_id];
  if (ref.users == 0) {
    const std::string xml = cyclone_config_xml(config);
    const dds_entity_t domain = dds_create_domain(config.domain_id, xml.c_str());
    if (domain < 0) {
      if (error) {
        *error = "cannot create DDS domain " + std::to_string(config.domain_id) + ": " +
                 dds_strretcode(domain) + " (check the deployment's telemetry interfaces)";
      }
      domains().erase(config.domain_id);
      return std::nullopt;
    }
    ref.domain = domain;
  }
  const dds_entity_t participant = dds_create_participant(config.domain_id, nullptr, nullptr);
  if (participant < 0) {
    if (error) *error = std::string("cannot create DDS participant: ") + dds_strretcode(participant);
    if (ref.users == 0) {
      dds_delete(ref.domain);
      domains().erase(config.domain_id);
    }
    return std::nullopt;
  }
  ++ref.users;
  return Participant(participant, config.domain_id);
}

Participant::Participant(Participant&& other) noexcept
    : participant_(std::exchange(other.participant_, 0)), domain_id_(other.domain_id_) {}

Participant& Participant::operator=(Participant&& other) noexcept {
  if (this != &other) {
    release();
    participant_ = std::exchange(other.participant_, 0);
    domain_id_ = other.domain_id_;
  }
  return *this;
}

Participant::~Participant() {
  release();
}

void Participant::release() noexcept {
  if (participant_ <= 0) return;
  dds_delete(participant_);
  participant_ = 0;
  std::lock_guard lock(g_domains_mutex);
  auto it = domains().find(domain_id_);
  if (it != domains().end() && --it->second.users == 0) {
    dds_delete(it->second.domain);
    domains().erase(it);
  }
}

}  // namespace focrt::telemetry
