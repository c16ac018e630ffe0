// The maglev stage's figures of merit (Hu & Kim Figs. 5-7) and plots, from a
// run's samples. Not real-time safe.
#pragma once

#include "analysis/samples_table.h"
#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

namespace hilnet {

// Per stepped axis (x, y, phi, z, theta, psi): error_after_1s (the largest
// |error| from 1 s after its step to the next step), rise_time_s,
// settling_time_s, peak_phase_current_a, and cross_axis (each other axis's
// largest |error| over the same interval), in m or rad.
nlohmann::json stage_metrics(const SamplesTable& t, const Scenario& s);

// Appends the stage's plots to a gnuplot script; returns their file names.
nlohmann::json stage_plots(const SamplesTable& t, std::ostream& gp);

}  // namespace hilnet
