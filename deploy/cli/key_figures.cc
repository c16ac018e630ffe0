#include "deploy/cli/key_figures.h"

#include <algorithm>
#include <sstream>

namespace hilnet {

namespace {

// v times scale, 4 significant digits, then the unit; "n/a" for null or absent.
std::string num(const nlohmann::json& v, double scale, const char* unit) {
  if (!v.is_number()) return "n/a";
  std::ostringstream os;
  os.precision(4);
  os << v.get<double>() * scale << unit;
  return os.str();
}

const nlohmann::json& field(const nlohmann::json& j, const char* key) {
  static const nlohmann::json kNull;
  return j.is_object() && j.contains(key) ? j[key] : kNull;
}

void plant_figures(const nlohmann::json& j, std::vector<KeyFigure>& out) {
  const nlohmann::json& m = field(j, "metrics");
  const std::string plant = j.value("plant", "");
  if (plant == "stepper") {
    std::string windows;
    for (const auto& w : field(m, "exposure_rms_per_window_m")) windows += (windows.empty() ? "" : ", ") + num(w, 1e9, "");
    const bool met = field(m, "spec_met").is_boolean() && m["spec_met"].get<bool>();
    out.push_back({"exposure RMS", num(field(m, "exposure_rms_m"), 1e9, " nm") + " worst window (" + windows + " nm), spec 10 nm " +
                                       (met ? "met" : "NOT met"), !met});
    const bool breached = j.value("y1_limit_breached", false);
    out.push_back({"max |y1|", num(field(m, "max_abs_y1_m"), 1e6, " um") + (breached ? " LIMIT BREACHED" : ""), breached});
    out.push_back({"peak forces", "F1 " + num(field(m, "peak_f1_n"), 1, " N") + ", F2 " + num(field(m, "peak_f2_n"), 1, " N") +
                                      ", saturated " + num(field(m, "saturated_time_s"), 1e3, " ms")});
    const nlohmann::json& reversals = field(m, "friction_reversals");
    out.push_back({"friction", reversals.is_number() ? std::to_string(reversals.get<long long>()) + " reversals" : "n/a"});
  } else if (plant == "stage") {
    for (const auto& [axis, a] : m.items()) {
      const bool rot = axis == "phi" || axis == "theta" || axis == "psi";
      const char* unit = rot ? " urad" : " um";
      out.push_back({axis + " step " + num(field(a, "step"), 1e6, unit),
                     "error after 1 s " + num(field(a, "error_after_1s"), 1e6, unit) + ", rise " +
                         num(field(a, "rise_time_s"), 1e3, " ms") + ", settling " + num(field(a, "settling_time_s"), 1e3, " ms") +
                         ", peak phase current " + num(field(a, "peak_phase_current_a"), 1, " A")});
    }
  } else {
    out.push_back({"overshoot", num(field(m, "overshoot_pct"), 1, " %")});
    out.push_back({"rise time", num(field(m, "rise_time_s"), 1e3, " ms")});
    out.push_back({"settling (2 %)", num(field(m, "settling_time_s"), 1e3, " ms")});
    out.push_back({"steady error", num(field(m, "steady_state_error_m"), 1e9, " nm")});
    if (m.contains("crossover_hz")) {
      out.push_back({"margins", "crossover " + num(field(m, "crossover_hz"), 1, " Hz") + ", phase margin " +
                                              num(field(m, "phase_margin_deg"), 1, " deg") + " (model " +
                                              num(field(m, "model_phase_margin_deg"), 1, " deg") + "), gain margin " +
                                              num(field(m, "gain_margin_db"), 1, " dB")});
    }
  }
}

void loop_figures(const nlohmann::json& j, std::vector<KeyFigure>& out) {
  const nlohmann::json& lat = field(j, "latency_us");
  out.push_back({"loop latency", "p50 " + num(field(lat, "p50"), 1, " us") + ", p99 " + num(field(lat, "p99"), 1, " us") +
                                     ", max " + num(field(lat, "max"), 1, " us")});
  out.push_back({"deadline misses", field(j, "deadline_misses").is_null()
                                        ? std::string("none counted (in process: no clock)")
                                        : std::to_string(j["deadline_misses"].get<uint64_t>()) + " (" +
                                              num(field(j, "deadline_miss_rate"), 100, " %") + ")"});
  const uint64_t trips = j.value("watchdog_trips", uint64_t{0});
  std::string watchdog = std::to_string(trips);
  const bool contact = j.value("contact", false);
  if (j.contains("contact")) watchdog += std::string(", contact ") + (contact ? "yes" : "no");
  out.push_back({"watchdog trips", watchdog, trips > 0 || contact});
  // The host-stall detector's verdicts (analysis/stall_attribution.h).
  if (const nlohmann::json& stalls = field(j, "stalls"); stalls.is_object()) {
    auto by_cause = [](const nlohmann::json& counts) {
      std::string text;
      for (const char* cause : {"host", "scheduler", "product", "unattributed"}) {
        text += (text.empty() ? "" : ", ") + std::string(cause) + " " + std::to_string(counts.value(cause, uint64_t{0}));
      }
      return text;
    };
    const bool product_trip = stalls["trips_by_cause"].value("product", uint64_t{0}) > 0;
    const uint64_t after_trip = stalls.value("misses_after_trip", uint64_t{0});
    out.push_back({"misses by cause", by_cause(stalls["misses_by_cause"]) +
                                          (after_trip > 0 ? "; " + std::to_string(after_trip) + " after the trip (plant safe)" : "")});
    if (trips > 0) out.push_back({"trips by cause", by_cause(stalls["trips_by_cause"]), product_trip});
  }
  if (j.value("emulator_pauses", uint64_t{0}) > 0) {
    out.push_back({"emulator pauses", std::to_string(j["emulator_pauses"].get<uint64_t>()) + ", " +
                                          num(field(j, "emulator_paused_s"), 1e3, " ms") +
                                          " in all (the plant process lost the CPU; emulated time held still)"});
  }
}

void run_figures(const nlohmann::json& j, std::vector<KeyFigure>& out) {
  if (j.contains("swaps")) {
    const auto& w = j["swaps"];
    const uint64_t missed = w.value("missed", uint64_t{0});
    out.push_back({"swaps", std::to_string(w.value("honoured", uint64_t{0})) + " of " + std::to_string(w.value("scheduled", uint64_t{0})) +
                                " honoured, " + std::to_string(missed) + " missed; " +
                                std::to_string(w.value("other_takeovers", uint64_t{0})) +
                                " other takeovers (failovers and hand-backs)",
                   missed > 0});
  }
  if (j.contains("failover_takeover_samples")) {
    out.push_back({"failover", field(j, "failover_takeover_samples").is_null()
                                   ? std::string("no takeover after the fault")
                                   : "takeover after " + j["failover_takeover_samples"].dump() + " samples",
                   field(j, "failover_takeover_samples").is_null()});
  }
  if (j.contains("can_bus")) {
    const auto& b = j["can_bus"];
    const bool overloaded = b.value("overloaded", false);
    out.push_back({"CAN bus", num(field(b, "bitrate_bps"), 1e-3, " kbit/s") + (b.value("fd", false) ? " (FD)" : "") +
                                  ", offered load " + num(field(b, "offered_load"), 100, " %") + ", frames waited up to " +
                                  num(field(b, "max_wait_us"), 1, " us") + ", " +
                                  std::to_string(b.value("dropped_frames", uint64_t{0})) + " dropped" +
                                  (overloaded ? "; OVERLOADED: the loop asks more of the bus than it carries" : ""),
                   overloaded});
    // Injected faults, as the plant saw them: what it rejected, lost, or missed while off the bus.
    const uint64_t rejected = b.value("corrupt_frames", uint64_t{0});
    const auto injected = b.value("injected", nlohmann::json::object());
    const auto off = b.value("bus_off", nlohmann::json::object());
    if (rejected > 0 || injected.value("corruptions", uint64_t{0}) > 0 || injected.value("drops", uint64_t{0}) > 0 ||
        off.value("episodes", uint64_t{0}) > 0) {
      out.push_back({"CAN faults", std::to_string(rejected) + " frames rejected by their CRC; the plant's own sends: " +
                                       std::to_string(injected.value("corruptions", uint64_t{0})) + " corrupted, " +
                                       std::to_string(injected.value("drops", uint64_t{0})) + " lost; " +
                                       std::to_string(off.value("episodes", uint64_t{0})) + " bus-off episodes",
                     false});
    }
    // The plant's heartbeat consumer: nodes it took for failed while they still commanded.
    std::string lost;
    const nlohmann::json nodes = b.value("nodes", nlohmann::json::object());
    for (const auto& [name, n] : nodes.items()) {
      const uint64_t losses = n.value("heartbeat_losses", uint64_t{0});
      if (losses == 0) continue;
      lost += (lost.empty() ? "" : "; ") + name + " " + std::to_string(losses) + " time(s), " +
              std::to_string(n.value("commands_without_heartbeat", uint64_t{0})) + " of its commands not applied";
    }
    if (!lost.empty()) out.push_back({"CAN heartbeat lost", lost, false});
  }
}

}  // namespace

std::vector<KeyFigure> key_figures(const nlohmann::json& summary) {
  std::vector<KeyFigure> out;
  plant_figures(summary, out);
  loop_figures(summary, out);
  run_figures(summary, out);
  return out;
}

}  // namespace hilnet
