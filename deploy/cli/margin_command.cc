#include "deploy/cli/margin_command.h"

#include "analysis/bearing_loop_model.h"
#include "common/config_node.h"
#include "controller_client/frequency.h"
#include "deploy/cli/sweep_command.h"
#include "run/scenario.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace hilnet {

namespace {

constexpr double kNoiseFloorM = 1e-6;

// Why a run counts as unstable, or "" when it is stable.
std::string instability(const nlohmann::json& summary) {
  if (summary.value("contact", false)) return "contact";
  if (summary.value("watchdog_trips", 0) > 0) return "watchdog trip";
  const auto& m = summary["metrics"];
  // Growth counts above the converters' noise (a few A/D quanta, tens of nm,
  // wander at random between the two windows).
  const bool above_noise = m.contains("final_error_peak_m") && m["final_error_peak_m"].is_number() &&
                           m["final_error_peak_m"].get<double>() > kNoiseFloorM;
  if (above_noise && m["error_growth"].is_number() && m["error_growth"].get<double>() > 1.0) return "error still growing";
  return "";
}

// For link delays: the model's delay margin on top of the rest of the loop's delay.
std::optional<double> model_critical_us(const MarginOptions& o, const std::string& key, double lo) {
  if (key != "link.delay_us" && key != "link.measurement.delay_us") return std::nullopt;
  std::vector<std::string> sets = o.overrides;
  sets.push_back(key + "=" + param_value_text(lo));
  const Scenario s = load_scenario(o.scenario_path, sets);
  if (s.plant != PlantType::kBearing || s.controller().type != "lead_lag") return std::nullopt;
  const BearingLoopModel model = bearing_loop_model(s, configured_delay_s(s));
  const double T = 1.0 / s.sample_rate_hz;
  const design::Margins m = design::margins([&](double w) { return model.loop_response(w); }, 2 * std::numbers::pi,
                                            std::numbers::pi / T * 0.99);
  if (!m.delay_margin_s) return std::nullopt;
  return lo + *m.delay_margin_s * 1e6;
}

}  // namespace

nlohmann::json run_margin(const MarginOptions& o) {
  const auto eq = o.param.find('=');
  const std::string key = o.param.substr(0, eq);
  if (key.empty()) throw ConfigError("--param: name the key (e.g. link.delay_us)");
  double lo = 0.0, hi = 0.0;
  bool bracketed = false;
  if (eq != std::string::npos) {
    const std::string range = o.param.substr(eq + 1);
    const auto colon = range.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      lo = std::stod(range.substr(0, colon));
      hi = std::stod(range.substr(colon + 1));
    } catch (const std::exception&) {
      throw ConfigError("--param " + o.param + ": expected KEY or KEY=LO:HI");
    }
    if (!(hi > lo)) throw ConfigError("--param " + o.param + ": HI must be above LO");
    bracketed = true;
  }
  if (!(o.tolerance > 0 && o.tolerance < 1)) throw ConfigError("--tolerance: must lie in (0, 1)");
  // Fails before any run when the key or a value is wrong.
  for (double v : {lo, bracketed ? hi : lo + 100.0}) {
    std::vector<std::string> sets = o.overrides;
    sets.push_back(key + "=" + param_value_text(v));
    load_scenario(o.scenario_path, sets);
  }
  const std::string dir = (std::filesystem::path(o.out_path).parent_path() / "margin_runs").string();
  nlohmann::json runs = nlohmann::json::array();
  auto stable = [&](double v) {
    std::vector<std::string> sets = o.overrides;
    sets.push_back(key + "=" + param_value_text(v));
    const std::string run_dir = dir + "/" + std::to_string(runs.size());
    const nlohmann::json summary = run_child(o.scenario_path, sets, run_dir);
    const std::string why = instability(summary);
    runs.push_back({{"value", v}, {"stable", why.empty()}, {"why", why.empty() ? nlohmann::json(nullptr) : nlohmann::json(why)},
                    {"error_growth", summary["metrics"].value("error_growth", nlohmann::json(nullptr))},
                    {"run_dir", run_dir}});
    std::fprintf(stderr, "hilnet margin: %s = %s: %s\n", key.c_str(), param_value_text(v).c_str(), why.empty() ? "stable" : why.c_str());
    return why.empty();
  };
  if (!stable(lo)) throw std::runtime_error("hilnet margin: the loop is already unstable at " + key + " = " + param_value_text(lo));
  if (!bracketed) {
    // Widen the step until the loop goes unstable.
    double step = 100.0;
    for (int i = 0;; ++i, step *= 2.0) {
      if (i == 20) throw std::runtime_error("hilnet margin: still stable at " + key + " = " + param_value_text(lo));
      hi = lo + step;
      if (!stable(hi)) break;
      lo = hi;
    }
  } else if (stable(hi)) {
    throw std::runtime_error("hilnet margin: still stable at the top of the bracket, " + key + " = " + param_value_text(hi));
  }
  while (hi - lo > o.tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  nlohmann::json out = {{"scenario", o.scenario_path}, {"param", key}, {"critical_value", 0.5 * (lo + hi)},
                        {"tolerance", 0.5 * (hi - lo)}, {"stable_below", lo}, {"unstable_at", hi}, {"runs", runs}};
  if (const auto model = model_critical_us(o, key, runs[0]["value"].get<double>())) {
    out["model_critical_value"] = *model;
    out["model_relative_error"] = (out["critical_value"].get<double>() - *model) / *model;
  }
  std::ofstream(o.out_path) << out.dump(2) << "\n";
  return out;
}

}  // namespace hilnet
