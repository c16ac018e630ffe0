#include "plant_server/stage_plant.h"

#include "sensors/counter_noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hilnet {

namespace {
const double kSqrt3 = std::sqrt(3.0);
}  // namespace

StagePlant::StagePlant(const StageParams& p) : p_(p), gamma1_(2.0 * std::numbers::pi / p.pitch_m) {
  for (auto [v, name] : {std::pair{p.mass_kg, "mass_kg"}, {p.izz_kg_m2, "izz_kg_m2"}, {p.ixx_kg_m2, "ixx_kg_m2"},
                         {p.iyy_kg_m2, "iyy_kg_m2"}, {p.force_constant_n_per_a, "force_constant_n_per_a"},
                         {p.pitch_m, "pitch_m"}, {p.nominal_gap_m, "nominal_gap_m"},
                         {p.current_limit_a, "current_limit_a"}, {p.ifm_quantum_m, "ifm_quantum_m"},
                         {p.ifm_velocity_quantum_m_per_s, "ifm_velocity_quantum_m_per_s"},
                         {p.distance_quantum_m, "distance_quantum_m"}, {p.acoustic_interval_s, "acoustic_interval_s"}}) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string("stage.") + name + " must be > 0");
  }
  if (p.ifm_y_half_span_m <= 0) throw std::invalid_argument("stage.ifm_y_half_span_m must be > 0");
  if (p.substeps < 1) throw std::invalid_argument("stage.substeps must be >= 1");
}

std::vector<std::string> StagePlant::state_names() const {
  return {"x_m", "y_m", "phi_rad", "vx_m_per_s", "vy_m_per_s", "vphi_rad_per_s",
          "z_m", "theta_rad", "psi_rad", "vz_m_per_s", "vtheta_rad_per_s", "vpsi_rad_per_s"};
}

std::vector<std::string> StagePlant::truth_names() const {
  return {"x_true_m", "y_true_m", "phi_true_rad", "z_true_m", "theta_true_rad", "psi_true_rad"};
}

PlantDescriptor StagePlant::descriptor(const std::string& instance, double sample_rate_hz) const {
  PlantDescriptor d;
  d.plant = kind();
  d.instance = instance;
  d.sample_rate_hz = sample_rate_hz;
  const double big = 1.0;  // counts are 32-bit: far beyond the stage's travel
  for (const char* n : {"ifm_x", "ifm_y1", "ifm_y2"}) d.measurements.push_back({n, "m", p_.ifm_quantum_m, 0, 0, -big, big, 0});
  for (const char* n : {"ifm_vx", "ifm_vy1", "ifm_vy2"}) {
    d.measurements.push_back({n, "m/s", p_.ifm_velocity_quantum_m_per_s, 0, 0, -big, big, 0});
  }
  for (const char* n : {"dist_1", "dist_2", "dist_3"}) d.measurements.push_back({n, "m", p_.distance_quantum_m, 0, 0, -big, big, 0});
  for (const char* motor : {"m1", "m2", "m3"}) {
    for (const char* phase : {"a", "b", "c"}) {
      d.commands.push_back({std::string(motor) + "_i" + phase, "A", 0.0, 0.0, 0.0, -p_.current_limit_a, p_.current_limit_a, 0.0});
    }
  }
  return d;
}

void StagePlant::initial_state(StateVector& x) const noexcept { x.fill(0.0); }

void StagePlant::motor_force(std::size_t i, const StateVector& x, const double* abc, double& f_plane,
                             double& f_z) const noexcept {
  const PlanarPoint& m = p_.motors[i];
  // Motors I and II commutate on y, motor III on x (small rotations move each).
  const double s = i < 2 ? x[kY] + m.x_m * x[kPhi] : x[kX] - m.y_m * x[kPhi];
  const double gap = p_.nominal_gap_m + x[kZ] + m.y_m * x[kTheta] - m.x_m * x[kPsi];
  const double amp = p_.force_constant_n_per_a * std::exp(-gamma1_ * (gap - p_.nominal_gap_m));
  const double alpha = (2.0 * abc[0] - abc[1] - abc[2]) / 3.0;  // the Clarke-like matrix of (1)
  const double beta = (abc[1] - abc[2]) / kSqrt3;
  const double c = std::cos(gamma1_ * s), sn = std::sin(gamma1_ * s);
  f_plane = amp * (c * alpha + sn * beta);
  f_z = amp * (-sn * alpha + c * beta);
}

double StagePlant::disturbance(double t, int axis, double std_dev) const noexcept {
  if (std_dev <= 0.0) return 0.0;
  // Piecewise constant over acoustic_interval_s, counter-based: the same in every loop mode.
  const auto slot = static_cast<uint64_t>(std::floor(t / p_.acoustic_interval_s));
  return sensors::counter_gaussian(p_.noise_seed, slot * 8 + static_cast<uint64_t>(axis), std_dev);
}

void StagePlant::derivatives(double t, const StateVector& x, const ChannelValues& held,
                             StateVector& xdot) const noexcept {
  double fp[3], fz[3];
  for (std::size_t i = 0; i < 3; ++i) motor_force(i, x, &held[3 * i], fp[i], fz[i]);
  const auto& m = p_.motors;
  double fx = fp[2] - p_.cable_stiffness_n_per_m * x[kX] + p_.cable_preload_x_n + disturbance(t, 0, p_.acoustic_force_std_n);
  double fy = fp[0] + fp[1] - p_.cable_stiffness_n_per_m * x[kY] + p_.cable_preload_y_n +
              disturbance(t, 1, p_.acoustic_force_std_n);
  double tz = m[0].x_m * fp[0] + m[1].x_m * fp[1] + disturbance(t, 2, p_.acoustic_torque_std_n_m);
  if (p_.motor3_x_force_torque) tz -= m[2].y_m * fp[2];
  double f = disturbance(t, 3, p_.acoustic_force_std_n), tth = disturbance(t, 4, p_.acoustic_torque_std_n_m),
         tps = disturbance(t, 5, p_.acoustic_torque_std_n_m);
  for (std::size_t i = 0; i < 3; ++i) {
    f += fz[i];
    tth += m[i].y_m * fz[i];
    tps -= m[i].x_m * fz[i];
  }
  xdot.fill(0.0);
  xdot[kX] = x[kVx];
  xdot[kY] = x[kVy];
  xdot[kPhi] = x[kVphi];
  xdot[kVx] = fx / p_.mass_kg;
  xdot[kVy] = fy / p_.mass_kg;
  xdot[kVphi] = tz / p_.izz_kg_m2;
  xdot[kZ] = x[kVz];
  xdot[kTheta] = x[kVtheta];
  xdot[kPsi] = x[kVpsi];
  // (9)-(11), measured from the levitated equilibrium (gravity balanced by the bearings).
  xdot[kVz] = (f - p_.kz_n_per_m * x[kZ] - p_.cz_n_s_per_m * x[kVz]) / p_.mass_kg;
  xdot[kVtheta] = (tth - p_.ktheta_n_m_per_rad * x[kTheta] - p_.ctheta_n_m_s_per_rad * x[kVtheta]) / p_.ixx_kg_m2;
  xdot[kVpsi] = (tps - p_.kpsi_n_m_per_rad * x[kPsi] - p_.cpsi_n_m_s_per_rad * x[kVpsi]) / p_.iyy_kg_m2;
}

void StagePlant::sensed_si(const StateVector& x, double* y) const noexcept {
  const double a = p_.ifm_y_half_span_m;
  y[kIfmX] = x[kX] - p_.ifm_x_at_y_m * x[kPhi];
  y[kIfmY1] = x[kY] - a * x[kPhi];
  y[kIfmY2] = x[kY] + a * x[kPhi];
  y[kIfmVx] = x[kVx] - p_.ifm_x_at_y_m * x[kVphi];
  y[kIfmVy1] = x[kVy] - a * x[kVphi];
  y[kIfmVy2] = x[kVy] + a * x[kVphi];
  for (std::size_t j = 0; j < 3; ++j) {
    const PlanarPoint& d = p_.distance_sensors[j];
    y[kDist1 + j] = x[kZ] + d.y_m * x[kTheta] - d.x_m * x[kPsi];
  }
}

void StagePlant::sense(double, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept {
  double y[kChannels];
  sensed_si(x, y);
  const double q[kChannels] = {p_.ifm_quantum_m, p_.ifm_quantum_m, p_.ifm_quantum_m,
                               p_.ifm_velocity_quantum_m_per_s, p_.ifm_velocity_quantum_m_per_s,
                               p_.ifm_velocity_quantum_m_per_s, p_.distance_quantum_m, p_.distance_quantum_m,
                               p_.distance_quantum_m};
  for (std::size_t j = 0; j < kChannels; ++j) {
    const double c = std::clamp(std::round(y[j] / q[j]), -2147483647.0, 2147483647.0);
    counts[j] = static_cast<int32_t>(c);
  }
}

ActuationResult StagePlant::actuate(const ChannelValues& command, ChannelValues& held,
                                    ChannelValues& applied) const noexcept {
  ActuationResult r;
  for (std::size_t j = 0; j < 9; ++j) {
    const double i = std::clamp(command[j], -p_.current_limit_a, p_.current_limit_a);
    r.clamped = r.clamped || i != command[j];
    held[j] = applied[j] = i;
  }
  return r;
}

void StagePlant::safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept {
  for (std::size_t j = 0; j < 9; ++j) held[j] = applied[j] = 0.0;  // drives off: the platen rests on its bearings
}

void StagePlant::hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept {
  for (std::size_t j = 0; j < 9; ++j) held[j] = command[j];
}

void StagePlant::truth(double, const StateVector& x, double* out) const noexcept {
  out[0] = x[kX];
  out[1] = x[kY];
  out[2] = x[kPhi];
  out[3] = x[kZ];
  out[4] = x[kTheta];
  out[5] = x[kPsi];
}

}  // namespace hilnet
