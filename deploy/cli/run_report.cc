#include "deploy/cli/run_report.h"

#include "analysis/run_metrics.h"
#include "analysis/stage_report.h"
#include "analysis/stepper_report.h"
#include "analysis/swap_audit.h"
#include "deploy/cli/bode_command.h"
#include "deploy/cli/plots.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  return nlohmann::json::parse(in, nullptr, false);
}
}  // namespace

// The peak |position - reference| over the last quarter of the run, and its
// ratio to the peak in the quarter before: above 1 the oscillation grows
// (hilnet margin's test of instability, with contact and watchdog trips).
struct ErrorTail {
  std::optional<double> final_peak_m, growth;
};
ErrorTail error_tail(const SamplesTable& t) {
  const SampleColumn& y = t.column("position_m");
  const SampleColumn& r = t.column("reference_position_m");
  const std::size_t n = t.rows();
  ErrorTail e;
  if (n < 8) return e;
  auto peak = [&](std::size_t from, std::size_t to) {
    double p = 0.0;
    for (std::size_t i = from; i < to; ++i) {
      if (!std::isnan(y[i]) && !std::isnan(r[i])) p = std::max(p, std::fabs(y[i] - r[i]));
    }
    return p;
  };
  const double before = peak(n / 2, 3 * n / 4), last = peak(3 * n / 4, n);
  e.final_peak_m = last;
  if (before > 0.0) e.growth = last / before;
  return e;
}

nlohmann::json link_json(const Scenario& s, const nlohmann::json& plant) {
  auto path = [](const LinkPathSettings& p) {
    const char* kinds[] = {"uniform", "normal", "empirical"};
    return nlohmann::json{{"delay_us", p.delay_s * 1e6}, {"jitter_us", p.jitter_s * 1e6},
                          {"jitter", kinds[static_cast<int>(p.jitter)]}, {"mean_delay_us", p.mean_delay_s() * 1e6},
                          {"loss", p.loss}};
  };
  return {{"command", path(s.link.command)}, {"measurement", path(s.link.measurement)}, {"seed", s.link.seed},
          {"lost_commands", plant.value("link_lost_commands", uint64_t{0})},
          {"lost_measurements", plant.value("link_lost_measurements", uint64_t{0})}};
}

const char* to_string(RunOutputs outputs) {
  switch (outputs) {
    case RunOutputs::kSummary: return "summary";
    case RunOutputs::kCsv: return "csv";
    case RunOutputs::kAll: return "all";
  }
  return "?";
}

RunOutputs parse_run_outputs(const std::string& word) {
  for (RunOutputs o : {RunOutputs::kSummary, RunOutputs::kCsv, RunOutputs::kAll}) {
    if (word == to_string(o)) return o;
  }
  throw ConfigError("--outputs " + word + ": expected summary, csv or all");
}

namespace {

// The plant's hand-overs between controllers, by kind, from the strengths
// the plant saw at each: to a stronger one (a swap, or the owner taking back
// what a standby held), a failover after the owner had been silent for
// failover_after_samples (the standby doing its job: the owner was stalled
// or dead), and a spurious one: to a weaker controller while the owner's
// commands kept coming within that allowance.
nlohmann::json classify_handovers(const nlohmann::json& takeovers, uint64_t failover_after_samples) {
  uint64_t to_stronger = 0, failovers = 0, spurious = 0;
  for (const auto& t : takeovers) {
    if (t["from_id"].get<uint32_t>() == 0) continue;  // the first owner
    if (t.value("to_strength", 0u) > t.value("from_strength", 0u)) ++to_stronger;
    else if (t["samples"].get<uint64_t>() + 1 >= failover_after_samples) ++failovers;
    else ++spurious;
  }
  return {{"to_stronger", to_stronger}, {"failovers", failovers}, {"spurious", spurious}};
}

}  // namespace

nlohmann::json write_run_report(const Scenario& s, const std::string& out_dir, const RunContext& ctx, RunOutputs outputs,
                                const SamplesTable* in_memory) {
  const std::string csv = out_dir + "/samples.csv";
  const SamplesTable from_csv = in_memory != nullptr ? SamplesTable{} : read_samples_csv(csv);
  const SamplesTable& table = in_memory != nullptr ? *in_memory : from_csv;  // not a copy: 8 bytes a cell
  if (outputs == RunOutputs::kSummary) fs::remove(csv);
  const nlohmann::json plant = read_json(out_dir + "/plant_stats.json");
  if (outputs == RunOutputs::kAll) {
    SamplesNotes notes;
    const nlohmann::json units = plant.value("sample_units", nlohmann::json::object());  // items() does not own it
    for (const auto& [name, unit] : units.items()) {
      if (unit.is_string()) notes.units[name] = unit.get<std::string>();
    }
    for (const auto& c : s.controllers) notes.controllers.emplace_back(c.name, c.settings.controller_id);
    write_samples_mat(table, notes, out_dir + "/samples.mat");
  }
  const nlohmann::json controller = read_json(out_dir + "/controller_stats.json");

  const Percentiles lat = percentiles(table.column("latency_us"));
  const bool stepper = s.plant == PlantType::kStepper;
  // A ring log that no longer holds the step has no step response to measure.
  const double log_start_s = static_cast<double>(plant.value("log_first_sample", uint64_t{0})) / s.sample_rate_hz;
  const bool step_logged = log_start_s <= s.controller().reference.step_time_s;
  // The step response of the bearing's position, or of a plugin plant's
  // first measured channel; the stepper and the stage have figures of their own.
  const std::string step_column = s.plant == PlantType::kBearing ? "position_m"
                                  : s.plant == PlantType::kPlugin ? first_measured_column(table)
                                                                   : "";
  const StepMetrics m = step_column.empty() || !step_logged
                            ? StepMetrics{}
                            : step_metrics(table.column("t_s"), table.column(step_column), s.controller().reference);
  const uint64_t samples = plant.value("samples", uint64_t{0});
  const uint64_t misses = plant.value("deadline_misses", uint64_t{0});
  const bool in_process = s.mode == RunMode::kInprocess;
  nlohmann::json summary = {
      {"scenario", s.name},
      {"plant", s.plant_name},
      {"controller", s.controller().name},
      // Which law, and for a user's law (plugin, python) which file holds it.
      {"controller_law", s.controller().user.path.empty()
                             ? nlohmann::json{{"type", s.controller().type}}
                             : nlohmann::json{{"type", s.controller().type}, {"source", s.controller().user.path}}},
      {"law_failure", controller.contains("law_failure") ? controller["law_failure"] : nlohmann::json(nullptr)},
      {"mode", to_string(s.mode)},
      {"transport", s.mode == RunMode::kInprocess ? "none" : to_string(s.transport)},
      {"sample_rate_hz", s.sample_rate_hz},
      {"samples", samples},
      {"samples_planned", s.session.samples},
      {"latency_us", {{"p50", lat.p50}, {"p90", lat.p90}, {"p99", lat.p99}, {"p999", lat.p999}, {"max", lat.max},
                      {"answered_samples", lat.count}}},
      // In process there is no clock to miss: the latency is the emulated d.
      {"deadline_misses", in_process ? nlohmann::json(nullptr) : nlohmann::json(misses)},
      {"deadline_miss_rate", in_process ? nlohmann::json(nullptr)
                             : nlohmann::json(samples ? static_cast<double>(misses) / static_cast<double>(samples) : 1.0)},
      {"stale_commands", plant.value("stale_commands", uint64_t{0})},
      {"rejected_commands", plant.value("rejected_commands", uint64_t{0})},
      {"clamped_commands", plant.value("clamped_commands", uint64_t{0})},
      {"foreign_commands", plant.value("foreign_commands", uint64_t{0})},  // from ids the run does not declare
      {"watchdog_trips", plant.value("watchdog_trips", uint64_t{0})},
      {"watchdog_trip_s", plant.value("watchdog_trip_s", -1.0)},
      {"watchdog_timeout_s", s.session.watchdog_timeout_s},
      {"last_valid_command_s", plant.value("last_valid_command_s", -1.0)},
      {"contact", plant.value("contact", false)},
      {"first_contact_s", plant.value("first_contact_s", -1.0)},
      {"first_contact_monotonic_ns", plant.value("first_contact_monotonic_ns", int64_t{-1})},  // real time: for the stall detector's episodes
      {"hold_expiries", plant.value("hold_expiries", uint64_t{0})},
      {"transitions", plant.contains("transitions") ? plant["transitions"] : nlohmann::json::array()},
      {"takeovers", plant.contains("takeovers") ? plant["takeovers"] : nlohmann::json::array()},
      {"applied_commands_by_controller", plant.value("applied_commands_by_controller", nlohmann::json::object())},
      {"security", s.security.enabled},
      {"security_periodic", ctx.periodic_protection.empty() ? nlohmann::json(nullptr) : nlohmann::json(ctx.periodic_protection)},
      {"metrics", {{"overshoot_pct", opt(m.overshoot_pct)},
                   {"rise_time_s", opt(m.rise_time_s)},
                   {"settling_time_s", opt(m.settling_time_s)},
                   {"steady_state_error_m", opt(m.steady_state_error_m)}}},
      {"controller_steps", controller.value("steps", uint64_t{0})},
      {"controller_step_us", controller.contains("step_us") ? controller["step_us"] : nlohmann::json(nullptr)},
      {"controller_max_gap_us", controller.value("max_gap_between_steps_us", 0.0)},
      {"controller_max_stall_us", controller.value("max_stall_us", 0.0)},
      {"shm_leftovers", ctx.shm_leftovers},
      {"dds_domain", ctx.dds_domain},
      {"interrupted", ctx.interrupted},
  };
  // The names of samples.csv's controller_id column.
  summary["controller_ids"] = nlohmann::json::object();
  for (const auto& c : s.controllers) summary["controller_ids"][c.name] = c.settings.controller_id;
  if (plant.contains("max_wake_lag_us")) summary["plant_max_wake_lag_us"] = plant["max_wake_lag_us"];
  // Simulated seconds per wall second of the loop alone (no start-up, no report).
  const double loop_wall_s = plant.value("loop_wall_s", 0.0);
  summary["loop_wall_s"] = loop_wall_s;
  summary["loop_realtime_factor"] =
      loop_wall_s > 0 ? nlohmann::json(static_cast<double>(samples) / s.sample_rate_hz / loop_wall_s) : nlohmann::json(nullptr);
  if (plant.contains("overruns")) {
    summary["emulator_pauses"] = plant["overruns"];
    summary["emulator_paused_s"] = plant.value("emulator_paused_s", 0.0);
  }
  {
    double sum = 0.0;
    for (double l : table.column("latency_us")) sum += std::isnan(l) ? 0.0 : l;
    summary["latency_us"]["mean"] = lat.count ? nlohmann::json(sum / static_cast<double>(lat.count)) : nlohmann::json(nullptr);
  }
  if (log_start_s > 0.0) {
    // A ring log (log.keep_last_s): samples.csv and the metrics cover its
    // window only; the latency is the plant's count over the whole run.
    summary["latency_us"] = plant["latency_whole_run_us"];
    summary["log_window_start_s"] = log_start_s;
  }
  summary["link"] = link_json(s, plant);
  if (plant.contains("can_bus")) summary["can_bus"] = plant["can_bus"];
  if (s.plant == PlantType::kBearing) {
    const ErrorTail tail = error_tail(table);
    summary["metrics"]["final_error_peak_m"] = opt(tail.final_peak_m);
    summary["metrics"]["error_growth"] = opt(tail.growth);
  }
  uint64_t rogue = 0;  // commands the plant applied from controllers not authorised to command it
  for (const auto& c : s.controllers) {
    if (!c.authorised) rogue += summary["applied_commands_by_controller"].value(std::to_string(c.settings.controller_id), uint64_t{0});
  }
  summary["rogue_commands_applied"] = rogue;
  if (!s.swaps.empty()) {
    double safe_from_s = -1.0;
    for (const auto& t : summary["transitions"]) {
      if (t["to"] == "safe") {
        safe_from_s = t["t_s"].get<double>();
        break;
      }
    }
    summary["swaps"] = swap_audit(s, summary["takeovers"], safe_from_s);
    for (auto& swap : summary["swaps"]["list"]) {
      if (swap["honoured"].get<bool>()) {
        swap["bump"] = handover_bump(table, swap["at_s"].get<double>() + swap["handover_delay_s"].get<double>(), kSwapWindowS / 2);
      }
    }
  }
  summary["handovers"] = classify_handovers(summary["takeovers"], plant.value("failover_after_samples", uint64_t{0}));
  summary["controllers_refused_by_security"] = ctx.controllers_refused;
  if (!ctx.stalls.is_null()) {
    // The first episodes only; stalls.json beside it has them all.
    constexpr std::size_t kEpisodesInSummary = 200;
    summary["stalls"] = ctx.stalls;
    auto& episodes = summary["stalls"]["episodes"];
    if (episodes.size() > kEpisodesInSummary) episodes.erase(episodes.begin() + kEpisodesInSummary, episodes.end());
    summary["stalls"]["episodes_listed"] = episodes.size();
  }
  if (!ctx.threads.is_null()) summary["threads"] = ctx.threads;
  // What reached the run and was not trusted (docs/security.md): remote
  // participants DDS-Security refused (seen by the plant), and what each
  // controller's own checks refused.
  nlohmann::json refusals = {{"participants", plant.value("participants_refused", uint64_t{0})},
                             {"measurements", 0}, {"finished_statuses", 0}, {"descriptors", 0}, {"foreign_samples", 0}};
  // Every operator request a controller handled (hilnet control, the scope's
  // page), in the order the controllers received them.
  nlohmann::json requests = nlohmann::json::array();
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const nlohmann::json c = i == 0 ? controller : read_json(out_dir + "/controller_stats_" + s.controllers[i].name + ".json");
    for (const char* what : {"measurements", "finished_statuses", "descriptors", "foreign_samples"}) {
      refusals[what] = refusals[what].get<uint64_t>() + c.value("refused", nlohmann::json::object()).value(what, uint64_t{0});
    }
    for (nlohmann::json r : c.value("requests", nlohmann::json::array())) {
      r["controller"] = s.controllers[i].name;
      r["action"] = action_name(static_cast<ControlRequest::Action>(r.value("action", 0)));
      requests.push_back(std::move(r));
    }
  }
  std::stable_sort(requests.begin(), requests.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a.value("received_at_seq", 0.0) < b.value("received_at_seq", 0.0);
  });
  summary["control_requests"] = requests;
  summary["security_refusals"] = refusals;
  summary["controllers_lost"] = nlohmann::json::array();
  for (const auto& c : ctx.controllers_lost) summary["controllers_lost"].push_back({{"name", c.name}, {"exit_code", c.exit_code}});
  // The orchestrator times its faults on the wall clock (after t0); the
  // plant's clock is behind it by the emulator's pauses before then.
  auto plant_time = [&](double wall_s) {
    if (wall_s < 0) return wall_s;
    double t = wall_s;
    for (const auto& p : plant.value("emulator_pauses_s", nlohmann::json::array())) {
      const double end_s = p[0].get<double>(), length_s = p[1].get<double>();
      if (end_s - length_s >= wall_s) break;
      t -= std::min(length_s, wall_s - (end_s - length_s));
    }
    return t;
  };
  const double killed_s = plant_time(ctx.killed_controller_at_s), isolated_s = plant_time(ctx.isolated_controller_at_s);
  if (killed_s >= 0) summary["killed_controller_at_s"] = killed_s;
  if (isolated_s >= 0) summary["isolated_controller_at_s"] = isolated_s;
  const double fault_s = std::max(killed_s, isolated_s);
  if (fault_s >= 0) {
    const auto samples = takeover_after_fault(summary["takeovers"], s.controllers.front().settings.controller_id, fault_s);
    summary["failover_takeover_samples"] = samples ? nlohmann::json(*samples) : nlohmann::json(nullptr);
  }
  if (stepper) {
    summary["metrics"] = stepper_metrics(table, s);
    summary["y1_limit_breached"] = summary["contact"];
    summary["first_y1_breach_s"] = summary["first_contact_s"];
    summary.erase("contact");
    summary.erase("first_contact_s");
  }
  if (s.plant == PlantType::kStage) {
    summary["metrics"] = stage_metrics(table, s);
    summary.erase("contact");
    summary.erase("first_contact_s");
  }
  summary["outputs"] = to_string(outputs);
  summary["plots"] = outputs == RunOutputs::kAll ? write_plots(table, out_dir, s)
                                                 : nlohmann::json::array();
  // The loop transmission reads samples.csv.
  if (s.plant == PlantType::kBearing && s.bearing.junction.enabled && !ctx.interrupted && outputs != RunOutputs::kSummary) {
    // A stepped sine at the junction: the run's loop transmission (hilnet bode).
    try {
      const nlohmann::json b = run_bode(out_dir, out_dir + "/bode.json");
      for (const char* k : {"crossover_hz", "phase_margin_deg", "gain_margin_db", "delay_margin_s", "max_model_error_db",
                            "max_model_error_deg", "fitted_extra_delay_s"}) {
        summary["metrics"][k] = b.value(k, nlohmann::json(nullptr));
      }
      if (b.contains("model")) summary["metrics"]["model_phase_margin_deg"] = b["model"]["phase_margin_deg"];
      summary["metrics"]["excluded_frequencies"] = b["excluded"].size();
      if (outputs == RunOutputs::kAll) summary["plots"].push_back("bode.png");
    } catch (const ConfigError& e) {
      // The run itself stands; its loop transmission could not be measured.
      summary["metrics"]["bode_error"] = e.what();
      summary["metrics"]["excluded_frequencies"] = s.bearing.junction.source.segments().size();
    }
  }
  std::ofstream(out_dir + "/summary.json") << summary.dump(2) << "\n";
  return summary;
}

}  // namespace hilnet
