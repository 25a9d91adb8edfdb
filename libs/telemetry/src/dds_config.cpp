#include "focrt/telemetry/dds_config.hpp"

#include <string_view>

namespace focrt::telemetry {
namespace {

// Names and addresses come from a validated deployment, but escape anyway so a stray '<' or '"' cannot
// change the structure of the XML.
std::string xml_escape(std::string_view in) {
  std::string out;
  out.reserve(in.size());
  for (char c : in) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

bool looks_like_address(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || c == '.' || c == ':')) return false;
  }
  return true;
}

}  // namespace

std::string cyclone_config_xml(const DdsConfig& config) {
  if (!config.cyclone_config_override.empty()) return config.cyclone_config_override;
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  for (const auto& itf : config.interfaces) {
    // Cyclone accepts either a name or an address attribute on NetworkInterface.
    xml += looks_like_address(itf) ? "<NetworkInterface address=\"" : "<NetworkInterface name=\"";
    xml += xml_escape(itf);
    xml += "\"/>";
  }
  xml += "</Interfaces><AllowMulticast>";
  xml += config.allow_multicast ? "true" : "false";
  xml += "</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>";
  xml += "<MaxAutoParticipantIndex>" + std::to_string(config.max_auto_participant_index) +
         "</MaxAutoParticipantIndex>";
  if (!config.peers.empty()) {
    xml += "<Peers>";
    for (const auto& peer : config.peers) xml += "<Peer address=\"" + xml_escape(peer) + "\"/>";
    xml += "</Peers>";
  }
  xml += "</Discovery></Domain></CycloneDDS>";
  return xml;
}

}  // namespace focrt::telemetry
