// hilnet bode RUN_DIR --out FILE.json: the loop transmission a run with a
// stepped sine at the bearing's summing junction measured (thesis Fig. 3-7),
// next to the model. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

// Measures -L = -a V_i / V_o and the plant with the controller divided out at
// every frequency of the sweep, their margins, and the model's; writes
// FILE.json, and bode.csv and bode.png beside it. Returns the JSON.
nlohmann::json run_bode(const std::string& run_dir, const std::string& out_path);

// A few lines for the terminal: margins measured and modelled, worst error.
std::string human_bode_summary(const nlohmann::json& b, const std::string& out_path);

// The stability margins of measured points {f_hz, mag_db, phase_deg} (phase
// unwrapped), by interpolation in log frequency between points: crossover_hz,
// phase_margin_deg, gain_margin_db, delay_margin_s (null where not crossed).
nlohmann::json measured_margins(const nlohmann::json& points);

}  // namespace hilnet
