#include "plant_server/plant_report.h"

#include "plant_server/sample_log.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

namespace {

// CLOCK_MONOTONIC of emulated time t_s: t0 + t, moved late by every pause the
// emulator took up to then. server_loop.cc records a pause that ended at wall
// time `end` after t0 at sample k, with end = k T + the pauses so far, all of
// them in whole nanoseconds; so each pause's sample is found exactly, and a
// time counts it from that sample on.
int64_t wall_ns_of(const RealtimeLoopStats& rt, int64_t period_ns, double t_s) {
  const double periods = t_s * 1e9 / static_cast<double>(period_ns);
  const auto k = static_cast<int64_t>(std::floor(periods + 1e-9));
  const auto within_ns = static_cast<int64_t>(std::llround((periods - static_cast<double>(k)) * static_cast<double>(period_ns)));
  int64_t held_ns = 0;
  for (const auto& [end_ns, length_ns] : rt.pauses) {
    if ((end_ns - held_ns - length_ns) / period_ns > k) break;
    held_ns += length_ns;
  }
  return rt.t0_ns + k * period_ns + std::max<int64_t>(0, within_ns) + held_ns;
}

// The samples whose command was not applied by the next sample, on the wall
// clock, for the host-stall detector (analysis/stall_attribution.h).
nlohmann::json late_samples_json(const PlantSession& s, const RealtimeLoopStats& rt) {
  constexpr uint64_t kMaxListed = 200'000;
  const double T = s.period_s();
  const int64_t period_ns = std::llround(T * 1e9);  // as server_loop.cc schedules
  nlohmann::json seq = nlohmann::json::array(), at = nlohmann::json::array(), latency = nlohmann::json::array();
  for (uint64_t k = s.first_logged_sample(); k < s.samples_taken() && seq.size() < kMaxListed; ++k) {
    const int64_t l = s.logged(k).latency_ns();
    if (!LatencyTally::missed(l, period_ns)) continue;
    seq.push_back(k);
    at.push_back(wall_ns_of(rt, period_ns, static_cast<double>(k) * T));
    latency.push_back(l);
  }
  // Past the record's first pauses the wall times are those of an emulator
  // that paused no more: say so.
  return {{"seq", seq}, {"at_monotonic_ns", at}, {"latency_ns", latency},
          {"pauses_complete", rt.pauses.size() < rt.pauses.capacity()}};
}

}  // namespace

nlohmann::json plant_stats_json(const PlantSession& s, const PlantDescriptor& d, const RealtimeLoopStats* rt) {
  const SessionCounters& c = s.counters();
  nlohmann::json j = {
      {"samples", s.samples_taken()},
      {"samples_planned", s.settings().samples},
      {"deadline_misses", s.deadline_misses()},
      {"rejected_commands", c.rejected_commands},
      {"clamped_commands", c.clamped_commands},
      {"stale_commands", c.stale_commands},
      {"not_owner_commands", c.not_owner_commands},
      {"foreign_commands", c.foreign_commands},
      {"failover_after_samples", s.settings().failover_after_samples},
      {"commands_in_safe_state", c.commands_in_safe_state},
      {"watchdog_trips", c.watchdog_trips},
      {"watchdog_trip_s", c.watchdog_trip_s},
      {"last_valid_command_s", c.last_valid_command_s},
      {"watchdog_timeout_s", s.settings().watchdog_timeout_s},
      {"contact", c.contact_samples > 0},
      {"contact_samples", c.contact_samples},
      {"first_contact_s", c.first_contact_s},
      {"safe_state", s.safe()},
      {"hold_last_command_samples", s.settings().hold_last_command_samples},
      {"hold_expiries", c.hold_expiries},
      {"link_lost_measurements", c.link_lost_measurements},
      {"link_lost_commands", c.link_lost_commands},
  };
  // Over every sample, also those a ring log (log_samples) no longer holds.
  const LatencyTally lat = s.whole_run_latency();
  j["latency_whole_run_us"] = {{"p50", lat.quantile_us(0.5)},   {"p90", lat.quantile_us(0.9)},
                               {"p99", lat.quantile_us(0.99)},  {"p999", lat.quantile_us(0.999)},
                               {"max", lat.max_us()},           {"mean", lat.mean_us()},
                               {"answered_samples", lat.answered()}};
  j["log_first_sample"] = s.first_logged_sample();
  nlohmann::json units = nlohmann::json::object();
  for (const SampleColumnSpec& c : sample_columns(s.model(), d)) units[c.name] = c.unit;
  j["sample_units"] = units;
  nlohmann::json transitions = nlohmann::json::array();
  for (const StateTransition& t : s.transitions()) {
    transitions.push_back({{"t_s", t.t_s},
                           {"to", t.to == StateTransition::To::kRunning ? "running" : "safe"},
                           {"why", t.why == StateTransition::Why::kFirstCommand ? "first valid command"
                                   : t.why == StateTransition::Why::kHoldExpired ? "no valid command for hold_last_command_samples"
                                                                                 : "watchdog timeout"}});
  }
  j["transitions"] = transitions;
  nlohmann::json takeovers = nlohmann::json::array();
  for (const Takeover& t : s.takeovers()) {
    takeovers.push_back({{"t_s", t.t_s}, {"from_id", t.from_id}, {"to_id", t.to_id}, {"samples", t.samples},
                         {"from_strength", t.from_strength}, {"to_strength", t.to_strength}});
  }
  j["takeovers"] = takeovers;
  nlohmann::json by_controller = nlohmann::json::object();
  for (const auto& [id, count] : c.applied_by_controller) {
    if (count > 0) by_controller[std::to_string(id)] = count;
  }
  j["applied_commands_by_controller"] = by_controller;
  if (rt != nullptr) {
    j["t0_monotonic_ns"] = rt->t0_ns;
    j["max_wake_lag_us"] = static_cast<double>(rt->max_wake_lag_ns) * 1e-3;
    j["overruns"] = rt->overruns;
    j["emulator_paused_s"] = static_cast<double>(rt->paused_ns) * 1e-9;
    nlohmann::json pauses = nlohmann::json::array();
    for (const auto& [end_ns, length_ns] : rt->pauses) pauses.push_back({end_ns * 1e-9, length_ns * 1e-9});
    j["emulator_pauses_s"] = pauses;  // [wall time after t0 when it ended, length]
    j["late_samples"] = late_samples_json(s, *rt);
    const int64_t period_ns = std::llround(s.period_s() * 1e9);
    if (c.first_contact_s >= 0) j["first_contact_monotonic_ns"] = wall_ns_of(*rt, period_ns, c.first_contact_s);
    if (c.watchdog_trips > 0) {
      j["watchdog_trip_monotonic_ns"] = wall_ns_of(*rt, period_ns, c.watchdog_trip_s);
      j["last_valid_command_monotonic_ns"] = wall_ns_of(*rt, period_ns, std::max(0.0, c.last_valid_command_s));
    }
  }
  return j;
}

}  // namespace hilnet
