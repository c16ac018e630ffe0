#include "deploy/cli/control_command.h"

#include "transport/fastdds/dds_profile.h"

#include "common/config_node.h"
#include "common/realtime_thread.h"
#include "common/untrusted_text.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/fastdds_transport.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <optional>
#include <thread>

namespace hilnet {

namespace {

using Statuses = std::map<std::string, ControllerStatus>;

// Gathers the latest status of every controller for at least listen_s, and
// on until `want` (or, when empty, anyone) has been heard or timeout_s passed:
// discovery of a new participant takes a moment.
void listen(OperatorEndpoint& op, double listen_s, double timeout_s, const std::string& want, Statuses& seen) {
  const int64_t start = monotonic_ns();
  const int64_t at_least = start + static_cast<int64_t>(listen_s * 1e9);
  const int64_t at_most = start + static_cast<int64_t>(std::max(listen_s, timeout_s) * 1e9);
  ControllerStatus s;
  while (true) {
    while (op.take_controller_status(s)) seen[s.name] = s;
    const int64_t now = monotonic_ns();
    const bool heard = want.empty() ? !seen.empty() : seen.count(want) > 0;
    if ((now >= at_least && heard) || now >= at_most) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void print_table(const Statuses& seen, bool json) {
  if (json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [name, s] : seen) {
      j.push_back({{"name", name}, {"controller_id", s.controller_id}, {"role", role_name(s.role)},
                   {"strength", s.strength}, {"steps", s.steps},
                   {"step_us", {{"p50", s.step_p50_us}, {"p99", s.step_p99_us}, {"max", s.step_max_us}}},
                   {"last_sample_age_s", s.last_sample_age_s}, {"last_seq", s.last_seq},
                   {"request_id", s.request_id}, {"request_result", s.request_result}});
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%-16s %4s %-8s %8s %10s %9s %9s %9s %12s  %s\n", "controller", "id", "role", "strength", "steps",
              "p50 [us]", "p99 [us]", "max [us]", "last sample", "last request");
  for (const auto& [name, s] : seen) {
    // Names and results come from the wire.
    std::printf("%-16s %4u %-8s %8u %10llu %9.2f %9.2f %9.2f %9.1f ms  %s\n", untrusted::for_terminal(name).c_str(),
                s.controller_id, role_name(s.role), s.strength, static_cast<unsigned long long>(s.steps), s.step_p50_us,
                s.step_p99_us, s.step_max_us, s.last_sample_age_s * 1e3, untrusted::for_terminal(s.request_result).c_str());
  }
}

}  // namespace

std::optional<uint64_t> agreed_sample(uint64_t seq, int64_t taken_ns, double period_s, double lead_s) {
  if (!std::isfinite(period_s) || period_s < 1e-6 || period_s > 1.0 || seq > (uint64_t{1} << 50)) return std::nullopt;
  const double since_s = std::clamp(static_cast<double>(monotonic_ns() - taken_ns) * 1e-9, 0.0, 3600.0);
  return seq + static_cast<uint64_t>(std::ceil((since_s + std::clamp(lead_s, 0.0, 3600.0)) / period_s));
}

namespace {

ControlRequest::Action action_of(const std::string& a) {
  ControlRequest::Action action;
  if (parse_action(a, action)) return action;
  throw std::invalid_argument("hilnet control: '" + a + "' is not an action (list, activate, standby, shadow, exit, set)");
}

}  // namespace

int run_control(const ControlOptions& o) {
  std::string args;
  for (const auto& kv : o.settings) args += (args.empty() ? "" : " ") + kv;
  if (o.action == "activate" && !activate_args_valid(args)) {
    std::fprintf(stderr, "hilnet control activate: '%s': expected nothing, bumpless=on or %s\n", args.c_str(), kActivateCold);
    return 2;
  }
  DdsOptions dds;
  dds.domain_id = o.domain;
  dds.instance = o.plant;
  // Data-sharing would hold the plant's measurement buffers for a reader that
  // takes only now and then, and stall the plant's writer; the operator reads
  // over the transport instead.
  dds.data_sharing = false;
  if (!o.dds_profile.empty()) {
    dds.profile_file = o.dds_profile;
    dds.profile_name = kHostProfileName;
  }
  for (const auto* name : {&o.plant, &o.identity}) {
    if (const std::string problem = name_problem(*name, /*allow_reserved=*/true); !problem.empty()) {
      std::fprintf(stderr, "hilnet control: '%s': %s\n", name->c_str(), problem.c_str());
      return 2;
    }
  }
  if (!o.security_dir.empty()) {
    dds.security_dir = o.security_dir;
    dds.identity = o.identity;
  }
  std::unique_ptr<OperatorEndpoint> op;
  try {
    op = o.transport == TransportKind::kCycloneDds ? cyclonedds::make_operator_endpoint(dds) : fastdds::make_operator_endpoint(dds);
  } catch (const SecurityRefused& e) {
    std::fprintf(stderr,
                 "hilnet control: %s; operating a plant needs an operator identity (deploy/security/make_identity.sh "
                 "DIR NAME operator)\n",
                 e.what());
    return 1;
  }
  const char* secured_hint = o.security_dir.empty() ? " (a secured run answers only with --security-dir DIR)" : "";
  Statuses seen;
  // A request needs only its target heard; a list listens the full listen_s.
  listen(*op, o.action == "list" ? o.listen_s : 0.2, o.timeout_s, o.action == "list" ? "" : o.controller, seen);
  if (o.action == "list") {
    if (seen.empty()) {
      std::fprintf(stderr, "hilnet control: no controller of plant '%s' answered on domain %d within %.1f s%s\n",
                   o.plant.c_str(), o.domain, std::max(o.listen_s, o.timeout_s), secured_hint);
      return 1;
    }
    print_table(seen, o.json);
    return 0;
  }
  ControlRequest r;
  r.action = action_of(o.action);
  r.target = o.controller;
  r.previous = o.previous == "exit" ? ControllerRole::kExiting : parse_role(o.previous);
  if (seen.count(o.controller) == 0) {
    std::fprintf(stderr, "hilnet control: plant '%s' has no controller named '%s' on domain %d%s\n", o.plant.c_str(),
                 o.controller.c_str(), o.domain, secured_hint);
    return 1;
  }
  r.args = args;
  r.id = static_cast<uint64_t>(monotonic_ns());
  const int64_t give_up = monotonic_ns() + static_cast<int64_t>(o.timeout_s * 1e9);
  Telemetry t;
  int64_t taken_ns = 0;
  while (taken_ns == 0 && monotonic_ns() < give_up) {
    while (op->take_telemetry(t)) taken_ns = monotonic_ns();  // the newest names the plant's newest sample
    if (taken_ns == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::optional<uint64_t> at_seq = taken_ns > 0 ? agreed_sample(t.seq, taken_ns, t.period_s, o.lead_s) : std::nullopt;
  if (!at_seq) {
    std::fprintf(stderr, "hilnet control: no telemetry from plant '%s' (or none that names a sample)\n", o.plant.c_str());
    return 1;
  }
  r.at_seq = r.action == ControlRequest::Action::kSet ? 0 : *at_seq;
  if (!op->publish_request(r, static_cast<int>(seen.size()), o.timeout_s)) {
    std::fprintf(stderr, "hilnet control: the request was not acknowledged by all %zu controllers\n", seen.size());
    return 1;
  }
  // The target answers in its status: request_id and the result.
  ControllerStatus s;
  while (monotonic_ns() < give_up) {
    while (op->take_controller_status(s)) {
      if (s.name != o.controller || s.request_id != r.id) continue;
      std::cout << o.controller << ": " << o.action << (r.args.empty() ? "" : " " + r.args) << ": "
                << untrusted::for_terminal(s.request_result) << "\n";
      return s.request_result == "ok" ? 0 : 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::fprintf(stderr, "hilnet control: '%s' did not answer within %.1f s\n", o.controller.c_str(), o.timeout_s);
  return 1;
}

}  // namespace hilnet
