// The figures a run is judged by, from its summary.json, rounded and with
// their units: the plant's own first (step metrics, exposure error, axes),
// then the loop's (latency, misses, watchdog, contact), then what the run
// did (swaps, failover, the bus). One list for the terminal summary and the
// head of report.html. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

struct KeyFigure {
  std::string label;  // "settling (2 %)"
  std::string value;  // "18.4 ms"
  bool alarm = false;  // a figure that says the run failed (spec not met, contact, limit breached)
};

std::vector<KeyFigure> key_figures(const nlohmann::json& summary);

}  // namespace hilnet
