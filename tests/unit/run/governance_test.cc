// A governance document read as the standard says (transport/governance.h):
// the first domain rule holding the domain, in it the first topic rule whose
// expression matches; comments ignored.
#include "transport/governance.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hilnet {
namespace {

const char* kTwoDomainRules = R"(<?xml version="1.0" encoding="utf-8"?>
<dds><domain_access_rules>
  <domain_rule>
    <domains><id>7</id><id_range><min>10</min><max>20</max></id_range></domains>
    <rtps_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</rtps_protection_kind>
    <topic_access_rules>
      <!-- <topic_rule><topic_expression>*</topic_expression><data_protection_kind>ENCRYPT</data_protection_kind></topic_rule> -->
      <topic_rule>
        <topic_expression>hilnet/*/measurement</topic_expression>
        <metadata_protection_kind>NONE</metadata_protection_kind>
        <data_protection_kind>SIGN</data_protection_kind>
      </topic_rule>
      <topic_rule><topic_expression>hilnet/*</topic_expression>
        <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind><data_protection_kind>ENCRYPT</data_protection_kind>
      </topic_rule>
    </topic_access_rules>
  </domain_rule>
  <domain_rule>
    <domains><id_range><min>0</min></id_range></domains>
    <topic_access_rules><topic_rule><topic_expression>*</topic_expression></topic_rule></topic_access_rules>
  </domain_rule>
</domain_access_rules></dds>
)";

TEST(Governance, TheFirstDomainRuleAndTheFirstMatchingTopicRuleDecide) {
  const Governance g(kTwoDomainRules, "governance.p7s");
  const auto measurement = g.protection(15, "hilnet/bearing/measurement");
  ASSERT_TRUE(measurement);
  EXPECT_EQ(*measurement, (TopicProtection{"SIGN_WITH_ORIGIN_AUTHENTICATION", "NONE", "SIGN"}));
  const auto command = g.protection(7, "hilnet/bearing/command");
  ASSERT_TRUE(command);
  EXPECT_EQ(*command, (TopicProtection{"SIGN_WITH_ORIGIN_AUTHENTICATION", "SIGN_WITH_ORIGIN_AUTHENTICATION", "ENCRYPT"}));
  // Outside the first rule's domains the second applies, whose kinds all default to NONE.
  const auto elsewhere = g.protection(21, "hilnet/bearing/command");
  ASSERT_TRUE(elsewhere);
  EXPECT_EQ(*elsewhere, (TopicProtection{"NONE", "NONE", "NONE"}));
  // In the first rule's domains a topic no rule of it matches is not covered (denied).
  EXPECT_FALSE(g.protection(7, "other"));
}

TEST(Governance, ADocumentWithoutDomainRulesOrWithABadDomainIsRefusedNamingIt) {
  EXPECT_THROW(Governance("<dds></dds>", "g.p7s"), std::runtime_error);
  try {
    Governance("<dds><domain_rule><domains><id>x1</id></domains></domain_rule></dds>", "g.p7s");
    ADD_FAILURE() << "a domain id that is no number was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "g.p7s: domain id 'x1' is not a number");
  }
}

}  // namespace
}  // namespace hilnet
