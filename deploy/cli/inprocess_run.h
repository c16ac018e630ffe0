// In-process mode: the same plant, session, loop and controller objects wired
// directly, no transport. For tests and the fastest sweeps. Not real-time safe.
#pragma once

#include "deploy/cli/scenario.h"

#include <string>

namespace hilnet {

// Runs the scenario in lockstep in this process and writes samples.csv,
// plant_stats.json and controller_stats.json into out_dir.
void run_inprocess(const Scenario& s, const std::string& out_dir);

}  // namespace hilnet
