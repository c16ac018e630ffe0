#include "deploy/cli/control_on_bus.h"

#include "common/realtime_thread.h"
#include "run/scenario.h"
#include "transport/socketcan/socketcan_transport.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

namespace hilnet {

int run_control_on_bus(const ControlOptions& o, const Scenario& s) {
  std::array<std::string, can::kMaxNodes + 1> names;
  for (const auto& c : s.controllers) names[c.settings.controller_id] = c.name;  // ids 1..kMaxNodes: the scenario checked
  std::string args;
  for (const auto& kv : o.settings) args += (args.empty() ? "" : " ") + kv;
  ControlRequest r;
  if (o.action != "list") {
    if (!parse_action(o.action, r.action)) {
      std::fprintf(stderr, "hilnet control: '%s' is not an action (list, activate, standby, shadow, exit)\n", o.action.c_str());
      return 2;
    }
    if (r.action == ControlRequest::Action::kSet) {
      std::fprintf(stderr, "hilnet control set: a parameter set does not fit a management frame; over CAN a scenario's tunings: set parameters\n");
      return 2;
    }
    if (r.action == ControlRequest::Action::kActivate && !activate_args_valid(args)) {
      std::fprintf(stderr, "hilnet control activate: '%s': expected nothing, bumpless=on or %s\n", args.c_str(), kActivateCold);
      return 2;
    }
    if (std::find(names.begin(), names.end(), o.controller) == names.end()) {
      std::fprintf(stderr, "hilnet control: %s has no controller named '%s'\n", s.file.c_str(), o.controller.c_str());
      return 2;
    }
    r.target = o.controller;
    r.args = args;
    r.previous = o.previous == "exit" ? ControllerRole::kExiting : parse_role(o.previous);
    r.at_seq = 0;  // at once: the bus names no sample every node agrees on
  }
  const PlantDescriptor d = make_plant(s)->descriptor(s.instance, s.sample_rate_hz);
  const auto op = can::make_operator_endpoint(s.can, d, names);
  // Heartbeats come every 0.2 s: listen for one of each node, or of the target.
  std::map<std::string, ControllerStatus> seen;
  auto listen = [&](double for_s, const std::function<bool()>& done) {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(for_s * 1e9);
    ControllerStatus st;
    while (monotonic_ns() < end) {
      while (op->take_controller_status(st)) seen[st.name] = st;
      if (done && done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  if (o.action == "list") {
    listen(o.listen_s, nullptr);
    if (seen.empty()) {
      std::fprintf(stderr, "hilnet control: no heartbeat on %s within %.1f s\n", s.can.interface.c_str(), o.listen_s);
      return 1;
    }
    if (o.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& [name, st] : seen) j.push_back({{"name", name}, {"node", st.controller_id}, {"role", role_name(st.role)}, {"strength", st.strength}});
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("%-16s %4s %-8s %8s\n", "controller", "node", "role", "strength");
      for (const auto& [name, st] : seen) std::printf("%-16s %4u %-8s %8u\n", name.c_str(), st.controller_id, role_name(st.role), st.strength);
    }
    return 0;
  }
  if (!listen(o.timeout_s, [&] { return seen.count(o.controller) > 0; })) {
    std::fprintf(stderr, "hilnet control: no heartbeat from '%s' on %s within %.1f s\n", o.controller.c_str(), s.can.interface.c_str(), o.timeout_s);
    return 1;
  }
  op->publish_request(r, 0, 0.0);
  // No acknowledgement on a bus: the target's heartbeat shows the role it took.
  const ControllerRole want = r.action == ControlRequest::Action::kActivate ? ControllerRole::kActive
                              : r.action == ControlRequest::Action::kStandby ? ControllerRole::kStandby
                              : r.action == ControlRequest::Action::kShadow  ? ControllerRole::kShadow
                                                                             : ControllerRole::kExiting;
  seen.erase(o.controller);
  // An activation is done when the plant applies the target's commands too
  // (its status frame says so): a strength that saturated its byte would not win.
  const uint32_t target_node = static_cast<uint32_t>(std::find(names.begin(), names.end(), o.controller) - names.begin());
  auto plant_agrees = [&] {
    uint32_t applied = 0;
    return r.action != ControlRequest::Action::kActivate || (op->applied_node(applied) && applied == target_node);
  };
  if (listen(o.timeout_s, [&] { return seen.count(o.controller) > 0 && seen[o.controller].role == want && plant_agrees(); })) {
    std::cout << o.controller << ": " << o.action << (args.empty() ? "" : " " + args) << ": ok (heartbeat: " << role_name(want)
              << (r.action == ControlRequest::Action::kActivate ? "; the plant applies its commands" : "") << ")\n";
    return 0;
  }
  if (r.action == ControlRequest::Action::kExit && seen.count(o.controller) == 0) {
    std::cout << o.controller << ": exit: ok (its heartbeat stopped)\n";
    return 0;
  }
  std::fprintf(stderr, "hilnet control: '%s' did not show role %s%s within %.1f s\n", o.controller.c_str(), role_name(want),
               r.action == ControlRequest::Action::kActivate ? " with the plant applying its commands" : "", o.timeout_s);
  return 1;
}

}  // namespace hilnet
