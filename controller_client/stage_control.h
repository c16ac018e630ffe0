// The maglev stage's controller (Hu & Kim, SPEC.md §3), one process for all
// nine phase currents: sensor geometry to the six DOFs; the integrator-
// augmented LQR of the horizontal mode (Q, R of (21)-(22)); the reduced-order
// LQG with integrators of the vertical mode ((25)-(29), the velocity
// estimator's gain from the Kalman equations (37)-(38)) with the set-point
// current u* of (28); DQ commutation, the inverse of (6), using the measured
// in-plane positions and gaps. Designed at construction.
#pragma once

#include "common/reference.h"
#include "controller_client/control_law.h"

#include <Eigen/Dense>

#include <array>
#include <complex>
#include <vector>

namespace hilnet {

struct StageModel {
  double mass_kg = 5.91, izz_kg_m2 = 0.054, ixx_kg_m2 = 0.033, iyy_kg_m2 = 0.025;
  double kz_n_per_m = 7.06e5, ktheta_n_m_per_rad = 1.115e4, kpsi_n_m_per_rad = 1.165e4;
  double cz_n_s_per_m = 0.0, ctheta_n_m_s_per_rad = 2.0, cpsi_n_m_s_per_rad = 2.0;
  double force_constant_n_per_a = 20.15, pitch_m = 50.98e-3, nominal_gap_m = 2.32e-3;
  // Motor centres and sensor points in the platen frame (x, y), metres.
  std::array<std::array<double, 2>, 3> motors{{{-49.745e-3, -44.8e-3}, {52.719e-3, -44.8e-3}, {-1.3e-3, 84.3e-3}}};
  double ifm_x_at_y_m = 0.0, ifm_y_half_span_m = 50e-3;
  std::array<std::array<double, 2>, 3> distance_sensors{{{-60e-3, -50e-3}, {60e-3, -50e-3}, {0.0, 70e-3}}};
};

struct StageControlParams {
  StageModel model;
  std::vector<double> q_horizontal{1e4, 1e4, 1e5, 1, 1, 1, 1e8, 1e8, 1e10};  // (21): [x y phi, velocities, integrators]
  std::vector<double> r_horizontal{1, 1, 1};                                 // (22)
  std::vector<double> q_vertical, r_vertical{1, 1, 1};                       // [z theta psi, velocities, integrators]
  std::vector<double> process_noise_vertical;      // Psi: accelerations' intensities (z, theta, psi)
  std::vector<double> measurement_noise_vertical;  // Theta: the displacements' noise intensities
  bool gap_compensation = true;                    // scale i_q, i_d by exp(gamma1 (gap - z0)) from the measured gap
};

struct StageDesign {
  Eigen::MatrixXd Kh;                        // 3 x 9 on [e_pos, vel, integral e]
  Eigen::MatrixXd Kv;                        // 3 x 9 on [e_z.., vel, integral e]
  Eigen::MatrixXd L;                         // 3 x 3 velocity-estimator gain, x2^ = b + L x1
  Eigen::MatrixXd obs_Phi, obs_Gamma;        // the estimator's b dynamics, ZOH at the sample rate, inputs [x1; u]
  Eigen::MatrixXd Av, Bv;                    // the vertical model (12), for u* (28)
  std::vector<std::complex<double>> horizontal_poles, vertical_poles, estimator_poles;
};

// Not real-time safe: throws std::invalid_argument naming a bad dimension or weight.
StageDesign design_stage(const StageControlParams& p, double sample_rate_hz);

// The inverse of (6): phase currents of one motor for the wanted (i_q, i_d) at
// commutation position s (m) and gap (m); the plant's force law then gives
// f_plane = K0 i_q, f_z = K0 i_d when the gaps agree. Real-time safe.
void commutate(const StageModel& m, double i_q, double i_d, double s_m, double gap_m, bool gap_compensation,
               double* i_abc) noexcept;

class StageControl final : public ControlLaw {
 public:
  StageControl(const StageControlParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant);
  void step(const Measurement& m, Command& out) noexcept override;
  void initialize_bumpless(const Measurement& m) noexcept override;
  const StageDesign& design() const noexcept { return d_; }

 private:
  void dofs(const Measurement& m, double* pos, double* vel) const noexcept;

  StageControlParams p_;
  ReferenceSettings reference_;
  ChannelScaling scaling_;
  StageDesign d_;
  double period_s_;
  Eigen::Matrix3d dist_inverse_;             // distance readings -> (z, theta, psi)
  std::array<double, 3> int_h_{}, int_v_{};  // integrals of the position errors
  std::array<double, 3> b_{};                // reduced-order estimator state
  Eigen::Matrix3d u_star_map_;               // pinv(B) of (28): B's lower block is square here
};

}  // namespace hilnet
