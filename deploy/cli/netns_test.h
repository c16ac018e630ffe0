// hilnet netns-test: plant, controller and standby as three hosts (network
// namespaces on one switch, deploy/netns/hosts.sh), the bearing loop across
// them through the Discovery Server, two swaps, then the active controller's
// links cut; and the same loop on one host over loopback, with a kill in
// place of the cut. Writes OUT/summary.json with both side by side.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

struct NetnsTestOptions {
  std::string out_dir;
  std::string scenario;   // default: deploy/scenarios/bearing_netns.yaml
  std::vector<std::string> overrides;
};

nlohmann::json run_netns_test(const NetnsTestOptions& o);
std::string human_netns_summary(const nlohmann::json& j, const std::string& out_dir);

}  // namespace hilnet
