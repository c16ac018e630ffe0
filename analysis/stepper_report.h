// The wafer stepper's figures of merit (thesis §7.2, SPEC.md §2) and plots,
// from a run's samples. Not real-time safe.
#pragma once

#include "analysis/samples_table.h"
#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

namespace hilnet {

// exposure_rms_m (the largest window RMS (7.3) of the true y2 error against
// the reference), exposure_rms_per_window_m, the same from the measured y2,
// max_abs_y1_m, peak forces, saturated_time_s, friction_reversals, spec_met.
nlohmann::json stepper_metrics(const SamplesTable& t, const Scenario& s);

// Appends the stepper's plots to a gnuplot script; returns their file names.
// y2_error_exposure.png shades the exposure windows and scales to the error in them.
nlohmann::json stepper_plots(const SamplesTable& t, const Scenario& s, std::ostream& gp);

}  // namespace hilnet
