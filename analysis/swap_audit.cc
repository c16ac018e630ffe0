#include "analysis/swap_audit.h"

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

}  // namespace hilnet
