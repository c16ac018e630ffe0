#include "deploy/cli/budget_command.h"

#include "analysis/bearing_loop_model.h"
#include "controller_client/frequency.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

namespace hilnet {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

double deg(double rad) { return rad * 180.0 / kPi; }
// The phase of a / b in degrees, in (-180, 180].
double phase_ratio_deg(Complex a, Complex b) { return deg(std::arg(a / b)); }

// The scenario's loop model with some of the plant's dynamics switched off
// (amplifier bandwidth, structural mode), no delay.
BearingLoopModel model_with(const Scenario& s, bool amplifier, bool mode) {
  Scenario v = s;
  if (!amplifier) v.bearing.amplifier.bandwidth_hz = 0.0;
  if (!mode) v.bearing.mode.enabled = false;
  return bearing_loop_model(v, 0.0);
}

double interpolate_phase(const nlohmann::json& points, double f) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    const double f0 = points[i - 1]["f_hz"], f1 = points[i]["f_hz"];
    if (f >= f0 && f <= f1) {
      const double u = (std::log(f) - std::log(f0)) / (std::log(f1) - std::log(f0));
      return points[i - 1]["phase_deg"].get<double>() * (1 - u) + points[i]["phase_deg"].get<double>() * u;
    }
  }
  throw ConfigError("the run did not measure at " + std::to_string(f) + " Hz (outside its sweep)");
}

std::string num(double v, const char* unit) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g %s", v, unit);
  return buf;
}

}  // namespace

nlohmann::json phase_budget(const BudgetOptions& o) {
  const Scenario s = load_scenario(o.scenario_path, o.overrides);
  if (s.controller().type != "lead_lag") throw ConfigError(o.scenario_path + ": controller: the budget needs a linear (lead_lag) controller");
  const double T = 1.0 / s.sample_rate_hz;
  const double computation_s = s.mode == RunMode::kRealtime ? 0.0 : s.lockstep.latency_s;
  // Transport: the link's configured mean, or what a run measured beyond the computation.
  double transport_s = s.link.measurement.mean_delay_s() + s.link.command.mean_delay_s();
  nlohmann::json bode;
  if (!o.run_dir.empty()) {
    std::ifstream in(o.run_dir + "/bode.json");
    if (!in) throw ConfigError(o.run_dir + ": no bode.json (run a scenario with an injection first)");
    bode = nlohmann::json::parse(in);
    if (bode.contains("measured_mean_latency_s")) {
      transport_s = std::max(0.0, bode["measured_mean_latency_s"].get<double>() - computation_s);
    }
  }
  const BearingLoopModel model = bearing_loop_model(s, computation_s + transport_s);
  double f = o.at_hz;
  if (f <= 0.0) {
    const design::Margins m = design::margins([&](double w) { return model.loop_response(w); }, 2 * kPi, kPi / T * 0.99);
    if (!m.gain_crossover_rad_s) throw ConfigError(o.scenario_path + ": the model loop has no crossover; give --at-hz");
    f = *m.gain_crossover_rad_s / (2 * kPi);
  }
  const double w = 2 * kPi * f;
  const BearingLoopModel bare = model_with(s, false, false);
  const Complex ideal_plant = bare.continuous_plant(w);
  // The ideal loop: the controller on the mechanics and probe, nothing else.
  const Complex ideal = model.controller_response(w) * model.junction_gain * model.filter_gain * ideal_plant;

  const double zoh = phase_ratio_deg(bare.discrete_plant(w), ideal_plant);
  const double filter = deg(std::arg(model.filter(w) / model.filter_gain));
  const double amp = phase_ratio_deg(model_with(s, true, false).continuous_plant(w), ideal_plant);
  const double mode = phase_ratio_deg(model_with(s, false, true).continuous_plant(w), ideal_plant);
  const double comp = -360.0 * f * computation_s;
  const double transport = -360.0 * f * transport_s;
  const double amp_hz = s.bearing.amplifier.bandwidth_hz;
  nlohmann::json sources = nlohmann::json::array();
  sources.push_back({{"source", "zero-order hold"}, {"phase_deg", zoh}, {"approximation_deg", -180.0 * f * T},
                     {"detail", "half a sample: -180 f T"}});
  sources.push_back({{"source", "RC anti-alias filter"}, {"phase_deg", filter},
                     {"detail", num(s.bearing.rc_filter.bandwidth_hz, "Hz") + " first order"}});
  sources.push_back({{"source", "current amplifier"}, {"phase_deg", amp},
                     {"detail", amp_hz > 0 ? num(amp_hz, "Hz") + " first order" : std::string("ideal")}});
  sources.push_back({{"source", "computation time"}, {"phase_deg", comp}, {"detail", num(computation_s * 1e6, "us")}});
  sources.push_back({{"source", "transport latency"}, {"phase_deg", transport},
                     {"detail", num(transport_s * 1e6, "us") + " mean" +
                                    (bode.is_null() ? std::string(" (configured link)") : std::string(" (measured)"))}});
  sources.push_back({{"source", "unmodelled structural mode"}, {"phase_deg", mode},
                     {"detail", s.bearing.mode.enabled ? num(s.bearing.mode.frequency_hz, "Hz") : std::string("off")}});
  double sum = 0.0;
  for (const auto& src : sources) sum += src["phase_deg"].get<double>();
  nlohmann::json out = {{"scenario", o.scenario_path}, {"f_hz", f}, {"sources", sources}, {"sum_deg", sum},
                        {"model_total_deg", phase_ratio_deg(model.loop_response(w), ideal)}};
  if (!bode.is_null()) {
    const double measured = interpolate_phase(bode["points"], f);
    double extra = measured - deg(std::arg(ideal));
    extra -= 360.0 * std::round(extra / 360.0);
    out["measured_total_deg"] = extra;
    out["unexplained_deg"] = extra - sum;
    out["run"] = o.run_dir;
  }
  if (!o.out_path.empty()) std::ofstream(o.out_path) << out.dump(2) << "\n";
  return out;
}

std::string human_budget(const nlohmann::json& b) {
  char line[200];
  std::string o;
  std::snprintf(line, sizeof line, "phase budget at %.1f Hz (relative to the controller on the bare mechanics):\n", b["f_hz"].get<double>());
  o += line;
  for (const auto& s : b["sources"]) {
    std::snprintf(line, sizeof line, "  %-28s %8.2f deg   %s\n", s["source"].get<std::string>().c_str(), s["phase_deg"].get<double>(),
                  s["detail"].get<std::string>().c_str());
    o += line;
  }
  std::snprintf(line, sizeof line, "  %-28s %8.2f deg\n  %-28s %8.2f deg\n", "sum", b["sum_deg"].get<double>(), "model, all together",
                b["model_total_deg"].get<double>());
  o += line;
  if (b.contains("measured_total_deg")) {
    std::snprintf(line, sizeof line, "  %-28s %8.2f deg   (%s)\n  %-28s %8.2f deg\n", "measured", b["measured_total_deg"].get<double>(),
                  b["run"].get<std::string>().c_str(), "unexplained", b["unexplained_deg"].get<double>());
    o += line;
  }
  return o;
}

}  // namespace hilnet
