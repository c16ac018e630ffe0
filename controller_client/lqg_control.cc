#include "controller_client/lqg_control.h"

#include "controller_client/bearing_control.h"
#include "controller_client/lqr.h"

#include <stdexcept>

namespace hilnet {


LqgDesign design_lqg(const LqgParams& p, double sample_rate_hz) {
  const double T = 1.0 / sample_rate_hz;
  const design::StateSpace c = design::stepper_state_space(p.mechanics);
  const Eigen::Index n = c.A.rows(), m = 2;
  design::StateSpace plant{c.A, c.B.leftCols(m), c.C, Eigen::MatrixXd::Zero(c.C.rows(), m), 0.0};
  const design::StateSpace zoh = design::c2d_zoh(plant, T);
  if (p.integrated_state >= static_cast<std::size_t>(n)) throw std::invalid_argument("integrated_state is not a state");
  if (p.position_state + (p.velocity_reference ? 1 : 0) >= static_cast<std::size_t>(n)) {
    throw std::invalid_argument("position_state is not a state");
  }
  // (8.6)-(8.8): q_I(k+1) = q_I(k) - T x_i(k) (+ T x_i,ref, an exogenous input),
  // or - T g y_j(k) when the measured output is integrated.
  Eigen::MatrixXd psi = Eigen::MatrixXd::Zero(1, n);
  if (p.integrate_measured_output) {
    if (p.reference_channel >= static_cast<std::size_t>(zoh.C.rows())) throw std::invalid_argument("reference_channel is not an output");
    psi = -T * p.reference_gain * zoh.C.row(static_cast<Eigen::Index>(p.reference_channel));
  } else {
    psi(0, static_cast<Eigen::Index>(p.integrated_state)) = -T;
  }
  const design::Augmented aug = design::augment_integrators(zoh.A, zoh.B, psi, true);
  LqgDesign d;
  d.Phi = zoh.A;
  d.Gamma = zoh.B;
  d.C = zoh.C;
  using design::diagonal_weights;
  const design::LqrResult lqr =
      design::dlqr(aug.A, aug.B, diagonal_weights(p.q_diag, n + 1, "q_diag"), diagonal_weights(p.r_diag, m, "r_diag"));
  d.K = lqr.K;
  d.regulator_poles = lqr.poles;
  if (p.lambda.size() != static_cast<std::size_t>(n)) throw std::invalid_argument("lambda: expected one row per state");
  const std::size_t w = p.lambda.empty() ? 0 : p.lambda[0].size();
  Eigen::MatrixXd G(n, static_cast<Eigen::Index>(w));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (p.lambda[static_cast<std::size_t>(i)].size() != w) throw std::invalid_argument("lambda: rows differ in length");
    for (std::size_t j = 0; j < w; ++j) G(i, static_cast<Eigen::Index>(j)) = p.lambda[static_cast<std::size_t>(i)][j];
  }
  const design::KalmanResult kf =
      design::dlqe(d.Phi, G, d.C, diagonal_weights(p.qe_diag, w, "qe_diag"),
                   diagonal_weights(p.re_diag, static_cast<std::size_t>(d.C.rows()), "re_diag"));
  d.Ke = kf.M;
  d.estimator_poles = design::eigenvalues(d.Phi - d.Ke * d.C * d.Phi);
  return d;
}

LqgControl::LqgControl(const LqgParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant)
    : p_(p), reference_(reference), scaling_(plant), d_(design_lqg(p, plant.sample_rate_hz)) {
  n_ = static_cast<std::size_t>(d_.Phi.rows());
  m_ = static_cast<std::size_t>(d_.Gamma.cols());
  p_count_ = static_cast<std::size_t>(d_.C.rows());
  period_s_ = 1.0 / plant.sample_rate_hz;
  require_fit(plant.plant == "stepper", "an LQG designed for the stepper, plant is '" + plant.plant + "'");
  require_fit(plant.measurements.size() == p_count_, "the design has " + std::to_string(p_count_) +
                                                       " outputs, the plant " + std::to_string(plant.measurements.size()));
  require_fit(plant.commands.size() == m_, "the design has " + std::to_string(m_) + " inputs, the plant " +
                                               std::to_string(plant.commands.size()));
  require_fit(p.reference_channel < p_count_, "reference_channel is not a measurement");
  for (std::size_t s : p.signal_states) require_fit(s < n_, "signal_states names a state the model lacks");
}

LqgControl::Vec LqgControl::predict(const Vec& x, const std::array<double, kMaxChannels>& u) const noexcept {
  Vec next{};
  for (std::size_t j = 0; j < n_; ++j) {
    double v = 0.0;
    for (std::size_t i = 0; i < n_; ++i) v += d_.Phi(j, i) * x[i];
    for (std::size_t k = 0; k < m_; ++k) v += d_.Gamma(j, k) * u[k];
    next[j] = v;
  }
  return next;
}

void LqgControl::step(const Measurement& m, Command& out) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  // Samples this controller never saw (a stalled host, a lost message): the
  // plant held the last command through them, so the prediction must too, or
  // the next innovation carries the whole gap into the forces.
  constexpr uint64_t kMaxGapSamples = 1000;
  const uint64_t gap = last_seq_ != kNoSeq && m.seq > last_seq_ + 1 ? m.seq - last_seq_ - 1 : 0;
  for (uint64_t g = 0; g < gap && g < kMaxGapSamples; ++g) x_pred_ = predict(x_pred_, u_last_);
  last_seq_ = m.seq;
  // Current estimate (8.15): x^ = x-bar + Ke (y - C x-bar).
  std::array<double, kMaxChannels> innovation{};
  for (std::size_t i = 0; i < p_count_; ++i) {
    double cx = 0.0;
    for (std::size_t j = 0; j < n_; ++j) cx += d_.C(i, j) * x_pred_[j];
    innovation[i] = scaling_.si(m, i) - cx;
  }
  Vec x_hat{};
  for (std::size_t j = 0; j < n_; ++j) {
    x_hat[j] = x_pred_[j];
    for (std::size_t i = 0; i < p_count_; ++i) x_hat[j] += d_.Ke(j, i) * innovation[i];
  }
  const ReferenceState r = reference_state_at(reference_, t);
  Vec x_ref{};
  x_ref[p_.position_state] = p_.reference_gain * r.position_m;
  if (p_.velocity_reference) x_ref[p_.position_state + 1] = p_.reference_gain * r.velocity_m_per_s;
  // (8.11) on the estimate: u = -K (x^ - x_ref) - K_I q_I.
  bool saturated = false;
  std::array<double, kMaxChannels> u{};
  for (std::size_t k = 0; k < m_; ++k) {
    double v = -d_.K(k, n_) * integral_;
    for (std::size_t j = 0; j < n_; ++j) v -= d_.K(k, j) * (x_hat[j] - x_ref[j]);
    u[k] = scaling_.clamp(k, v);
    saturated = saturated || u[k] != v;
  }
  // (8.6), held while a force saturates (anti-windup).
  const double z = p_.integrate_measured_output ? p_.reference_gain * scaling_.si(m, p_.reference_channel)
                                                : x_hat[p_.integrated_state];
  const double z_ref = p_.integrate_measured_output ? p_.reference_gain * r.position_m : x_ref[p_.integrated_state];
  if (!saturated) integral_ += period_s_ * (z_ref - z);
  // Prediction (8.16) with the forces the plant will actually apply.
  x_pred_ = predict(x_hat, u);
  u_last_ = u;
  out.count = static_cast<uint32_t>(m_);
  for (std::size_t k = 0; k < m_; ++k) out.values[k] = u[k];
  out.reference_count = static_cast<uint32_t>(p_count_);
  for (std::size_t i = 0; i < p_count_ && i < kMaxReferences; ++i) {
    out.reference[i] = i == p_.reference_channel ? r.position_m : 0.0;
  }
  out.signal_count = static_cast<uint32_t>(std::min(p_.signal_states.size(), kMaxSignals));
  for (std::size_t i = 0; i < out.signal_count; ++i) out.signals[i] = x_hat[p_.signal_states[i]];
}

void LqgControl::initialize_bumpless(const Measurement& m) noexcept {
  // At rest where the sensors say: y1 = -q5 and y2 = -q3 - q5 - q7 with q7 = 0.
  x_pred_.fill(0.0);
  const double y1 = scaling_.si(m, 0), y2 = scaling_.si(m, 1);
  x_pred_[4] = -y1;
  x_pred_[2] = -y2 + y1;
  integral_ = 0.0;
  u_last_.fill(0.0);
  for (std::size_t k = 0; m.applied_seq != kNoSeq && k < m_ && k < m.applied_count; ++k) u_last_[k] = m.applied[k];
  last_seq_ = kNoSeq;
}

}  // namespace hilnet
