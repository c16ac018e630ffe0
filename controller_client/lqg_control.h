// LQG state-command control, thesis ch. 8: ZOH model of the plant, an
// integrator on one state (8.6)-(8.11), LQR gains from Q and R, and a current
// estimator (8.15)-(8.17) whose gain is the steady-state Kalman gain for the
// noise model Lambda, Qe, Re (8.31)-(8.33). The reference commands one state
// (and optionally its derivative the next): for the stepper y2 = -q3, so
// q3_ref = -y2_ref and q4_ref = -y2_ref'. Designed at construction, with the
// project's Riccati solvers.
#pragma once

#include "common/reference.h"
#include "controller_client/control_law.h"
#include "controller_client/stepper_model.h"

#include <vector>

namespace hilnet {

struct LqgParams {
  design::StepperMechanics mechanics;        // the design model
  std::vector<double> q_diag;                // states then the integrator
  std::vector<double> r_diag;                // one per command
  std::size_t integrated_state = 2;          // q3 (8.6), by its estimate
  // Integrate the measured output reference_gain * y[reference_channel]
  // instead (= q3 + q5 + q7 for the stepper): an estimator biased by an
  // unmodelled force (stiction) then cannot leave a steady error in y2.
  bool integrate_measured_output = false;
  std::vector<std::vector<double>> lambda;   // how the process noise enters, states x noises
  std::vector<double> qe_diag, re_diag;      // process and measurement noise covariances
  std::size_t reference_channel = 1;         // y2: the measurement the scenario's reference is for
  std::size_t position_state = 2;            // the state the reference commands
  double reference_gain = -1.0;              // x_ref[position_state] = gain * r
  bool velocity_reference = true;            // x_ref[position_state + 1] = gain * r'
  std::vector<std::size_t> signal_states{2, 3, 4, 6};  // estimates sent for the record
};

struct LqgDesign {
  Eigen::MatrixXd Phi, Gamma, C;  // ZOH model at the sample rate
  Eigen::MatrixXd K;              // m x (n + 1): u = -K [x - x_ref; q_I]
  Eigen::MatrixXd Ke;             // current-estimator gain, n x p
  std::vector<std::complex<double>> regulator_poles, estimator_poles;
};

// Not real-time safe: throws std::invalid_argument naming a bad dimension or weight.
LqgDesign design_lqg(const LqgParams& p, double sample_rate_hz);

class LqgControl final : public ControlLaw {
 public:
  LqgControl(const LqgParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant);
  void step(const Measurement& m, Command& out) noexcept override;
  void initialize_bumpless(const Measurement& m) noexcept override;
  const LqgDesign& design() const noexcept { return d_; }

 private:
  static constexpr std::size_t kN = 16;
  using Vec = std::array<double, kN>;

  // x-bar(k+1) = Phi x + Gamma u (8.16).
  Vec predict(const Vec& x, const std::array<double, kMaxChannels>& u) const noexcept;

  LqgParams p_;
  ReferenceSettings reference_;
  ChannelScaling scaling_;
  LqgDesign d_;
  std::size_t n_, m_, p_count_;
  double period_s_;
  Vec x_pred_{};      // x-bar(k): the prediction from k - 1
  double integral_ = 0.0;
  std::array<double, kMaxChannels> u_last_{};  // what the plant holds until our next command lands
  uint64_t last_seq_ = kNoSeq;
};

}  // namespace hilnet
