// What a DDS-Security governance document (OMG DDS-Security 1.1, 9.4.1.2)
// says protects a topic, read from the text the CA signed: hilnet compares it
// with what a scenario asks (a security.dir made with another --periodic
// would otherwise be reported as the scenario's choice). Not real-time safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hilnet {

// The document's protection kinds as it spells them: NONE, SIGN, ENCRYPT,
// SIGN_WITH_ORIGIN_AUTHENTICATION, ENCRYPT_WITH_ORIGIN_AUTHENTICATION.
struct TopicProtection {
  std::string rtps;      // the domain rule's rtps_protection_kind (whole messages)
  std::string metadata;  // the topic rule's metadata_protection_kind (submessages)
  std::string data;      // the topic rule's data_protection_kind (payloads)
  bool operator==(const TopicProtection&) const = default;
};

class Governance {
 public:
  // Throws std::runtime_error naming what is malformed (`what` names the document).
  Governance(const std::string& xml, const std::string& what);
  // The first domain rule whose domains hold `domain`, and in it the first
  // topic rule whose expression matches `topic` (fnmatch, as the standard
  // says); nullopt when none does (the vendor then denies the topic).
  std::optional<TopicProtection> protection(int domain, const std::string& topic) const;

 private:
  struct DomainRange {
    long min = 0, max = 0;
  };
  struct TopicRule {
    std::string expression, metadata, data;
  };
  struct DomainRule {
    std::vector<DomainRange> domains;
    std::string rtps;
    std::vector<TopicRule> topics;
  };
  std::vector<DomainRule> rules_;
};

}  // namespace hilnet
