#include "analysis/swap_audit.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

nlohmann::json swap_audit(const Scenario& s, const nlohmann::json& takeovers, double safe_from_s) {
  auto id_of = [&](const std::string& name) -> int64_t {
    for (const auto& c : s.controllers) {
      if (c.name == name) return c.settings.controller_id;
    }
    return -1;
  };
  const double period_s = 1.0 / s.sample_rate_hz;
  int64_t owner = s.controllers.empty() ? -1 : s.controllers.front().settings.controller_id;
  std::size_t next = 0;  // the next takeover not yet walked past
  std::vector<bool> explained(takeovers.size(), false);
  nlohmann::json list = nlohmann::json::array();
  uint64_t honoured = 0;
  for (const ControlRequest& r : s.swaps) {
    if (r.action != ControlRequest::Action::kActivate) continue;
    const double at_s = static_cast<double>(r.at_seq) * period_s;
    const int64_t target = id_of(r.target);
    while (next < takeovers.size() && takeovers[next].value("t_s", 0.0) < at_s - period_s) {
      owner = takeovers[next].value("to_id", int64_t{0});
      ++next;
    }
    // Honoured: the target owns the plant at the end of the window, having
    // held it at the swap or taken it within the window.
    const bool safe = safe_from_s >= 0 && at_s >= safe_from_s;  // nobody commands a safe plant
    double handover_s = owner == target ? at_s : -1.0;  // -1: the target never had it
    int64_t owner_at_end = owner;
    for (std::size_t i = next; i < takeovers.size(); ++i) {
      const double t = takeovers[i].value("t_s", 0.0);
      if (t > at_s + kSwapWindowS) break;
      owner_at_end = takeovers[i].value("to_id", int64_t{0});
      if (owner_at_end == target && handover_s < 0) {
        handover_s = t;
        explained[i] = true;
      }
    }
    const bool ok = !safe && owner_at_end == target && handover_s >= 0;
    if (ok) ++honoured;
    list.push_back({{"at_s", at_s},
                    {"to", r.target},
                    {"honoured", ok},
                    {"handover_delay_s", ok ? nlohmann::json(handover_s - at_s) : nlohmann::json(nullptr)}});
  }
  uint64_t unexplained = 0;
  for (bool e : explained) unexplained += e ? 0 : 1;
  return {{"scheduled", list.size()},
          {"honoured", honoured},
          {"missed", list.size() - honoured},
          {"window_s", kSwapWindowS},
          {"other_takeovers", unexplained},
          {"list", list}};
}

std::optional<uint64_t> takeover_after_fault(const nlohmann::json& takeovers, int64_t from_id, double fault_s) {
  for (const nlohmann::json& t : takeovers) {
    if (t.value("from_id", int64_t{0}) == from_id && t.value("t_s", 0.0) >= fault_s - 0.005) {
      return t.value("samples", uint64_t{0});
    }
  }
  return std::nullopt;
}

nlohmann::json handover_bump(const SamplesTable& t, double handover_s, double window_s) {
  const int time = t.index("t_s");
  if (time < 0 || t.rows() < 3 || t.names.size() < 3) return nullptr;
  const SampleColumn& ts = t.columns[static_cast<std::size_t>(time)];
  // The first measured channel and its reference (samples.csv's column 1).
  const std::string measured = first_measured_column(t);
  if (measured.empty() || t.index(measured) < 0) return nullptr;
  const SampleColumn& r = t.columns[1];
  const SampleColumn& y = t.column(measured);
  std::vector<const SampleColumn*> commanded;
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    if (t.names[i].find("_commanded_") != std::string::npos) commanded.push_back(&t.columns[i]);
  }
  const auto at = std::lower_bound(ts.begin(), ts.end(), handover_s);
  const std::size_t k = static_cast<std::size_t>(at - ts.begin());
  if (k < 2 || k >= t.rows() || ts[k] - ts.front() < window_s || ts.back() - ts[k] < window_s) return nullptr;
  auto command_step = [&](std::size_t i) {
    double step = 0.0;
    for (const SampleColumn* c : commanded) {
      if (!std::isnan((*c)[i]) && !std::isnan((*c)[i - 1])) step = std::max(step, std::fabs((*c)[i] - (*c)[i - 1]));
    }
    return step;
  };
  double step_before = 0.0, error_before = 0.0, error_after = 0.0;
  for (std::size_t i = k - 1; i >= 1 && ts[i] >= handover_s - window_s; --i) {
    step_before = std::max(step_before, command_step(i));
    if (!std::isnan(y[i]) && !std::isnan(r[i])) error_before = std::max(error_before, std::fabs(r[i] - y[i]));
  }
  for (std::size_t i = k; i < t.rows() && ts[i] <= handover_s + window_s; ++i) {
    if (!std::isnan(y[i]) && !std::isnan(r[i])) error_after = std::max(error_after, std::fabs(r[i] - y[i]));
  }
  return {{"window_s", window_s},
          {"command_step_at_handover", command_step(k)},
          {"command_step_max_before", step_before},
          {"error_peak_after", error_after},
          {"error_peak_before", error_before}};
}

}  // namespace hilnet
