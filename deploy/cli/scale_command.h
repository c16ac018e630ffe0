// hilnet scale: N loops of one scenario on this host at once (N plant and N
// controller processes, each loop its own plant instance and DDS domain), for
// N = 1, 2, ... until the loops break or --max-loops. Deadline-miss rate and
// latency against N. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

struct ScaleOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  int max_loops = 8;
  // A set of loops is broken when any loop misses more than this fraction of
  // its deadlines, trips its watchdog or touches a pole face.
  double broken_miss_rate = 0.05;
};

// Writes scale.csv (a row per N), scale.json and scale.png; returns scale.json.
nlohmann::json run_scale(const ScaleOptions& o);

}  // namespace hilnet
