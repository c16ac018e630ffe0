#include "plant_server/stepper_plant.h"

#include "sensors/counter_noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hilnet {

namespace {
// Below this the coarse stage counts as at rest (it is set exactly to zero at
// every located reversal, so this only absorbs rounding).
constexpr double kRestVelocity_m_per_s = 1e-12;
constexpr int kBisections = 32;
constexpr int kMaxEventsPerStep = 8;

void check_positive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string("stepper.") + name + " must be > 0");
}
}  // namespace

StepperPlant::StepperPlant(const StepperParams& p)
    : p_(p),
      viscous_friction_n_s_per_m_(p.friction.model == StepperFriction::Model::kViscousSign ? p.friction.viscous_n_s_per_m : 0.0),
      lvdt_(p.lvdt.bits, p.lvdt.quantum_m * std::ldexp(1.0, p.lvdt.bits - 1)),
      interferometer_(p.interferometer.bits, p.interferometer.quantum_m * std::ldexp(1.0, p.interferometer.bits - 1)) {
  for (auto [v, name] : {std::pair{p.m1_kg, "m1_kg"}, {p.m2_kg, "m2_kg"}, {p.m3_kg, "m3_kg"}, {p.m4_kg, "m4_kg"},
                         {p.f1_limit_n, "f1_limit_n"}, {p.f2_limit_n, "f2_limit_n"}, {p.y1_limit_m, "y1_limit_m"}}) {
    check_positive(v, name);
  }
  if (!(p.friction.coulomb_n >= 0)) throw std::invalid_argument("stepper.friction.coulomb_n must be >= 0");
  if (!(p.friction.viscous_n_s_per_m >= 0)) throw std::invalid_argument("stepper.friction.viscous_n_s_per_m must be >= 0");
  if (p.substeps < 1) throw std::invalid_argument("stepper.substeps must be >= 1");
}

std::vector<std::string> StepperPlant::state_names() const {
  return {"q1_base_m", "q2_base_m_per_s", "q3_coarse_m", "q4_coarse_m_per_s",
          "q5_fine_m", "q6_fine_m_per_s", "q7_mirror_m", "q8_mirror_m_per_s"};
}

std::vector<std::string> StepperPlant::truth_names() const {
  return {"y1_true_m", "y2_true_m", "q3_true_m", "q4_true_m_per_s", "q5_true_m", "q7_true_m"};
}

PlantDescriptor StepperPlant::descriptor(const std::string& instance, double sample_rate_hz) const {
  PlantDescriptor d;
  d.plant = kind();
  d.instance = instance;
  d.sample_rate_hz = sample_rate_hz;
  // volts_per_count 0: the sensors report lengths directly, no converter volts.
  d.measurements.push_back({"y1", "m", lvdt_.quantum(), 0.0, 0.0, lvdt_.to_value(lvdt_.min_code()),
                            lvdt_.to_value(lvdt_.max_code()), 0.0});
  d.measurements.push_back({"y2", "m", interferometer_.quantum(), 0.0, 0.0,
                            interferometer_.to_value(interferometer_.min_code()),
                            interferometer_.to_value(interferometer_.max_code()), 0.0});
  // si_per_count 0: forces are applied as commanded (within the limits), not quantised.
  d.commands.push_back({"f1", "N", 0.0, 0.0, 0.0, -p_.f1_limit_n, p_.f1_limit_n, 0.0});
  d.commands.push_back({"f2", "N", 0.0, 0.0, 0.0, -p_.f2_limit_n, p_.f2_limit_n, 0.0});
  return d;
}

void StepperPlant::initial_state(StateVector& x) const noexcept { x.fill(0.0); }

double StepperPlant::floor_acceleration_m_per_s2(double t) const noexcept {
  if (!p_.floor.enabled) return 0.0;
  return p_.floor.e1_m_per_s2 * std::cos(p_.floor.w1_rad_s * t) + p_.floor.e2_m_per_s2 * std::cos(p_.floor.w2_rad_s * t);
}

// (7.10)-(7.13) with the matrix signs of (7.14): friction acts on the coarse
// stage against the base exactly as F1 does, so it enters as F1 + f.
void StepperPlant::derivatives_in(Regime r, double fixed_friction_n, double t, const StateVector& x,
                                  const ChannelValues& held, StateVector& xdot) const noexcept {
  const double m1 = p_.m1_kg, m2 = p_.m2_kg, m3 = p_.m3_kg, m4 = p_.m4_kg;
  const double coulomb = p_.friction.coulomb_n;
  // The sign models: the Coulomb part as sampled at the step's start, the
  // viscous part (smooth) at every stage.
  const double f = r == Regime::kStuck             ? holding_friction_n(x, held)
                   : r == Regime::kSlidingPositive ? -coulomb
                   : r == Regime::kSlidingNegative ? coulomb
                                                   : fixed_friction_n - viscous_friction_n_s_per_m_ * x[kQ4];
  const double f1 = held[0] + f, f2 = held[1];
  const double base = p_.k1_n_per_m * x[kQ1] + p_.b1_n_s_per_m * x[kQ2];   // leg force on m1, sign of (7.6)
  const double flexure = p_.k3_n_per_m * x[kQ5] + p_.b3_n_s_per_m * x[kQ6];
  const double coupling = p_.k4_n_per_m * x[kQ7] + p_.b4_n_s_per_m * x[kQ8];
  const double a1 = (-base - f1) / m1;                  // x1''
  const double a2 = (flexure + f1 - f2) / m2;           // x2''
  const double a3 = (-flexure + coupling + f2) / m3;    // x3''
  const double a4 = -coupling / m4;                     // x4''
  xdot[kQ1] = x[kQ2];
  xdot[kQ2] = a1 - floor_acceleration_m_per_s2(t);
  xdot[kQ3] = r == Regime::kStuck ? 0.0 : x[kQ4];
  xdot[kQ4] = r == Regime::kStuck ? 0.0 : a2 - a1;
  xdot[kQ5] = x[kQ6];
  xdot[kQ6] = a3 - a2;
  xdot[kQ7] = x[kQ8];
  xdot[kQ8] = a4 - a3;
}

double StepperPlant::holding_friction_n(const StateVector& x, const ChannelValues& held) const noexcept {
  const double m1 = p_.m1_kg, m2 = p_.m2_kg;
  const double base = p_.k1_n_per_m * x[kQ1] + p_.b1_n_s_per_m * x[kQ2];
  const double flexure = p_.k3_n_per_m * x[kQ5] + p_.b3_n_s_per_m * x[kQ6];
  // q4' = (flexure + F1e - F2)/m2 + (base + F1e)/m1 = 0, solved for F1e = F1 + f.
  const double f1e = -(flexure / m2 - held[1] / m2 + base / m1) / (1.0 / m2 + 1.0 / m1);
  return f1e - held[0];
}

StepperPlant::Regime StepperPlant::regime(const StateVector& x, const ChannelValues& held) const noexcept {
  if (x[kQ4] > kRestVelocity_m_per_s) return Regime::kSlidingPositive;
  if (x[kQ4] < -kRestVelocity_m_per_s) return Regime::kSlidingNegative;
  const double hold = holding_friction_n(x, held);
  if (std::fabs(hold) <= p_.friction.coulomb_n) return Regime::kStuck;
  // Breaking away: it moves the way the net force pushes, against the holding force.
  return hold > 0 ? Regime::kSlidingNegative : Regime::kSlidingPositive;
}

bool StepperPlant::regime_ends(Regime r, const StateVector& x, const ChannelValues& held) const noexcept {
  switch (r) {
    case Regime::kStuck: return std::fabs(holding_friction_n(x, held)) > p_.friction.coulomb_n;
    case Regime::kSlidingPositive: return x[kQ4] < 0.0;
    case Regime::kSlidingNegative: return x[kQ4] > 0.0;
    case Regime::kFixedForce: return false;
  }
  return false;
}

double StepperPlant::sampled_coulomb_n(const StateVector& x) const noexcept {
  const double v = x[kQ4];
  return -p_.friction.coulomb_n * (v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0);
}

void StepperPlant::rk4_in(Regime r, double fixed_friction_n, double t, double h, const ChannelValues& held,
                          StateVector& x) const noexcept {
  StateVector k1{}, k2{}, k3{}, k4{}, tmp{};
  derivatives_in(r, fixed_friction_n, t, x, held, k1);
  for (std::size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
  derivatives_in(r, fixed_friction_n, t + 0.5 * h, tmp, held, k2);
  for (std::size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
  derivatives_in(r, fixed_friction_n, t + 0.5 * h, tmp, held, k3);
  for (std::size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + h * k3[i];
  derivatives_in(r, fixed_friction_n, t + h, tmp, held, k4);
  for (std::size_t i = 0; i < kStates; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

// Coulomb friction is discontinuous in q4, so no fixed-step integrator may
// step across a reversal or a breakaway: each interval is integrated in one
// regime (stuck: q4 held at zero and the friction whatever keeps it there;
// sliding: 10 N against the motion), the instant the regime stops holding is
// located by bisection, and integration restarts from there in the new regime.
// The sign models do what an explicit fixed-step simulation that computes the
// friction once per step does instead: one Coulomb force for the whole step,
// from the velocity at its start.
void StepperPlant::integrate(double t, double h, const ChannelValues& held, StateVector& x) const noexcept {
  if (p_.friction.model != StepperFriction::Model::kStick) {
    rk4_in(Regime::kFixedForce, sampled_coulomb_n(x), t, h, held, x);
    return;
  }
  double done = 0.0;
  for (int events = 0; done < h; ++events) {
    const double rest = h - done;
    const Regime r = regime(x, held);
    if (r == Regime::kStuck) x[kQ4] = 0.0;
    StateVector end = x;
    rk4_in(r, 0.0, t + done, rest, held, end);
    if (events == kMaxEventsPerStep || !regime_ends(r, end, held)) {
      x = end;
      return;
    }
    double lo = 0.0, hi = rest;
    StateVector at_hi = end;
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      StateVector trial = x;
      rk4_in(r, 0.0, t + done, mid, held, trial);
      if (regime_ends(r, trial, held)) {
        hi = mid;
        at_hi = trial;
      } else {
        lo = mid;
      }
    }
    x = at_hi;
    if (r != Regime::kStuck) x[kQ4] = 0.0;  // the reversal itself: at rest for an instant
    done += hi;
  }
}

void StepperPlant::derivatives(double t, const StateVector& x, const ChannelValues& held,
                               StateVector& xdot) const noexcept {
  if (p_.friction.model != StepperFriction::Model::kStick) {
    derivatives_in(Regime::kFixedForce, sampled_coulomb_n(x), t, x, held, xdot);
    return;
  }
  derivatives_in(regime(x, held), 0.0, t, x, held, xdot);
}

bool StepperPlant::constrain(StateVector& x) const noexcept { return std::fabs(x[kQ5]) >= p_.y1_limit_m; }

double StepperPlant::noise(double t_s, int channel, double std_m) const noexcept {
  if (std_m <= 0.0) return 0.0;
  // Counter-based: the same run gives the same noise, whatever the loop mode.
  const auto ticks = static_cast<uint64_t>(std::llround(t_s * 1e9));
  return sensors::counter_gaussian(p_.noise_seed, ticks * 4 + static_cast<uint64_t>(channel), std_m);
}

void StepperPlant::sensed_si(const StateVector& x, double* y) const noexcept {
  y[0] = -x[kQ5];                        // y1 = -q5 (text of §7.3; see docs/results.md)
  y[1] = -x[kQ3] - x[kQ5] - x[kQ7];      // y2, (7.16)
}

void StepperPlant::sense(double t_s, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept {
  double y[2];
  sensed_si(x, y);
  counts[0] = lvdt_.to_code(y[0] + noise(t_s, 0, p_.lvdt.noise_std_m));
  counts[1] = interferometer_.to_code(y[1] + noise(t_s, 1, p_.interferometer.noise_std_m));
}

ActuationResult StepperPlant::actuate(const ChannelValues& command, ChannelValues& held,
                                      ChannelValues& applied) const noexcept {
  ActuationResult r;
  const double limits[2] = {p_.f1_limit_n, p_.f2_limit_n};
  for (std::size_t j = 0; j < 2; ++j) {
    const double f = std::clamp(command[j], -limits[j], limits[j]);
    r.clamped = r.clamped || f != command[j];
    held[j] = applied[j] = f;
  }
  return r;
}

void StepperPlant::safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept {
  held[0] = held[1] = applied[0] = applied[1] = 0.0;  // drives off
}

void StepperPlant::hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept {
  held[0] = command[0];
  held[1] = command[1];
}

void StepperPlant::truth(double, const StateVector& x, double* out) const noexcept {
  sensed_si(x, out);
  out[2] = x[kQ3];
  out[3] = x[kQ4];
  out[4] = x[kQ5];
  out[5] = x[kQ7];
}

}  // namespace hilnet
