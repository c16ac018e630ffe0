// The model of the bearing's sampled loop, piece by piece, as the thesis drew
// it for Fig. 3-7: the RC filter in front of the A/D, the controller C(z), and
// the ZOH discretisation (with the loop's delay) of amplifier, target and
// probe, linearised at the operating point. Built from a scenario; the pieces
// are what `hilnet bode` compares against and `hilnet budget` apportions.
// Not real-time safe.
#pragma once

#include "controller_client/c2d.h"
#include "run/scenario.h"

#include <complex>
#include <optional>

namespace hilnet {

struct BearingLoopModel {
  design::StateSpace plant;      // D/A volts (differential drive) -> probe volts V_i, continuous
  double sample_period_s = 2e-4;
  double delay_s = 0.0;          // sample to D/A update: computation plus link
  double junction_gain = 1.0;    // a: the share of V_i the junction passes on (1 without one)
  double filter_gain = 0.5, filter_pole_rad_s = 0.0;
  std::optional<design::TransferFunction> controller;  // A/D volts -> D/A volts; linear laws only

  using Complex = std::complex<double>;
  // V_o -> A/D input volts: the RC filter, acting on the continuous signal.
  Complex filter(double w_rad_s) const;
  // D/A volts -> V_i, continuous (no hold, no delay).
  Complex continuous_plant(double w_rad_s) const;
  // D/A volts -> V_i, sampled: ZOH, delay, amplifier, mechanics, probe.
  Complex discrete_plant(double w_rad_s) const;
  // What `hilnet bode` calls the plant: the loop with the controller divided
  // out, V_o -> (A/D volts -> D/A volts cut) -> a V_i.
  Complex plant_response(double w_rad_s) const { return junction_gain * filter(w_rad_s) * discrete_plant(w_rad_s); }
  Complex controller_response(double w_rad_s) const;    // requires `controller`
  // The negative loop transmission -L = C(z) * plant_response.
  Complex loop_response(double w_rad_s) const { return controller_response(w_rad_s) * plant_response(w_rad_s); }
};

// The scenario's bearing loop with the given delay (sample to D/A update).
// Throws ConfigError for another plant.
BearingLoopModel bearing_loop_model(const Scenario& s, double delay_s);

// The delay the scenario puts between a sample and its D/A update, as far as
// it is configured: lockstep's d plus the link's mean delays (real time adds
// the transport's own, which only a run measures).
double configured_delay_s(const Scenario& s);

}  // namespace hilnet
