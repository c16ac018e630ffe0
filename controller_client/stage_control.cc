#include "controller_client/stage_control.h"

#include "controller_client/bearing_control.h"
#include "controller_client/c2d.h"
#include "controller_client/estimators.h"
#include "controller_client/lqr.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hilnet {

namespace {

double gamma1(const StageModel& m) { return 2.0 * std::numbers::pi / m.pitch_m; }

}  // namespace

StageDesign design_stage(const StageControlParams& p, double sample_rate_hz) {
  const StageModel& m = p.model;
  const double K = m.force_constant_n_per_a;
  StageDesign d;
  // Horizontal (8): pure masses, inputs [i1q, i2q, i3q].
  Eigen::MatrixXd Ah = Eigen::MatrixXd::Zero(6, 6), Bh = Eigen::MatrixXd::Zero(6, 3), Cp = Eigen::MatrixXd::Zero(3, 6);
  Ah.topRightCorner(3, 3).setIdentity();
  Bh(3, 2) = K / m.mass_kg;
  Bh(4, 0) = Bh(4, 1) = K / m.mass_kg;
  Bh(5, 0) = K * m.motors[0][0] / m.izz_kg_m2;
  Bh(5, 1) = K * m.motors[1][0] / m.izz_kg_m2;
  Cp.leftCols(3).setIdentity();
  const design::Augmented h = design::augment_integrators(Ah, Bh, Cp, false);
  using design::diagonal_weights;
  const design::LqrResult lh =
      design::lqr(h.A, h.B, diagonal_weights(p.q_horizontal, 9, "q_horizontal"), diagonal_weights(p.r_horizontal, 3, "r_horizontal"));
  d.Kh = lh.K;
  d.horizontal_poles = lh.poles;
  // Vertical (9)-(12): springs and dampers, inputs [i1d, i2d, i3d]; B from Table 1 and the arms.
  Eigen::MatrixXd Av = Eigen::MatrixXd::Zero(6, 6), Bv = Eigen::MatrixXd::Zero(6, 3);
  Av.topRightCorner(3, 3).setIdentity();
  Av(3, 0) = -m.kz_n_per_m / m.mass_kg;
  Av(4, 1) = -m.ktheta_n_m_per_rad / m.ixx_kg_m2;
  Av(5, 2) = -m.kpsi_n_m_per_rad / m.iyy_kg_m2;
  Av(3, 3) = -m.cz_n_s_per_m / m.mass_kg;
  Av(4, 4) = -m.ctheta_n_m_s_per_rad / m.ixx_kg_m2;
  Av(5, 5) = -m.cpsi_n_m_s_per_rad / m.iyy_kg_m2;
  for (int i = 0; i < 3; ++i) {
    Bv(3, i) = K / m.mass_kg;
    Bv(4, i) = K * m.motors[static_cast<std::size_t>(i)][1] / m.ixx_kg_m2;
    Bv(5, i) = -K * m.motors[static_cast<std::size_t>(i)][0] / m.iyy_kg_m2;
  }
  d.Av = Av;
  d.Bv = Bv;
  const design::Augmented v = design::augment_integrators(Av, Bv, Cp, false);
  const design::LqrResult lv =
      design::lqr(v.A, v.B, diagonal_weights(p.q_vertical, 9, "q_vertical"), diagonal_weights(p.r_vertical, 3, "r_vertical"));
  d.Kv = lv.K;
  d.vertical_poles = lv.poles;
  // (25)-(29), (37)-(38): the velocities x2 from the measured displacements x1;
  // for the pair (A22, A12) the displacements' derivatives are the "measurement".
  const Eigen::MatrixXd A12 = Av.topRightCorner(3, 3), A22 = Av.bottomRightCorner(3, 3);
  const design::ContinuousKalmanResult kf =
      design::kalman(A22, Eigen::MatrixXd::Identity(3, 3), A12, diagonal_weights(p.process_noise_vertical, 3, "process_noise_vertical"),
                     diagonal_weights(p.measurement_noise_vertical, 3, "measurement_noise_vertical"));
  d.L = kf.L;
  const design::ReducedOrderObserver obs = design::reduced_order_observer(Av, Bv, 3, d.L);
  d.estimator_poles = design::eigenvalues(obs.F);
  Eigen::MatrixXd inputs(3, 6);
  inputs << obs.G, obs.H;
  const design::StateSpace b = design::c2d_zoh({obs.F, inputs, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Zero(3, 6), 0.0},
                                               1.0 / sample_rate_hz);
  d.obs_Phi = b.A;
  d.obs_Gamma = b.B;
  return d;
}

void commutate(const StageModel& m, double i_q, double i_d, double s_m, double gap_m, bool gap_compensation,
               double* abc) noexcept {
  const double g = gamma1(m);
  const double scale = gap_compensation ? std::exp(g * (gap_m - m.nominal_gap_m)) : 1.0;
  const double c = std::cos(g * s_m), s = std::sin(g * s_m);
  // [alpha; beta] = R(gamma1 s)^T [i_q; i_d], then the zero-sum inverse of the Clarke-like matrix.
  const double alpha = scale * (c * i_q - s * i_d), beta = scale * (s * i_q + c * i_d);
  const double r3 = std::sqrt(3.0) / 2.0;
  abc[0] = alpha;
  abc[1] = -0.5 * alpha + r3 * beta;
  abc[2] = -0.5 * alpha - r3 * beta;
}

StageControl::StageControl(const StageControlParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant)
    : p_(p), reference_(reference), scaling_(plant), d_(design_stage(p, plant.sample_rate_hz)),
      period_s_(1.0 / plant.sample_rate_hz) {
  require_fit(plant.plant == "stage", "a maglev stage controller, plant is '" + plant.plant + "'");
  require_fit(plant.measurements.size() == 9, "expected 9 sensor channels, plant has " + std::to_string(plant.measurements.size()));
  require_fit(plant.commands.size() == 9, "expected 9 phase currents, plant has " + std::to_string(plant.commands.size()));
  Eigen::Matrix3d D;
  for (int j = 0; j < 3; ++j) {
    const auto& s = p.model.distance_sensors[static_cast<std::size_t>(j)];
    D.row(j) << 1.0, s[1], -s[0];
  }
  if (std::fabs(D.determinant()) < 1e-12) throw std::invalid_argument("distance sensors are collinear: z, theta, psi not observable");
  dist_inverse_ = D.inverse();
  const Eigen::Matrix3d B2 = d_.Bv.bottomRows(3);
  if (std::fabs(B2.determinant()) < 1e-12) throw std::invalid_argument("the vertical input matrix is singular");
  u_star_map_ = B2.inverse();
}

void StageControl::dofs(const Measurement& m, double* pos, double* vel) const noexcept {
  const double a = p_.model.ifm_y_half_span_m;
  const double y1 = scaling_.si(m, 1), y2 = scaling_.si(m, 2), vy1 = scaling_.si(m, 4), vy2 = scaling_.si(m, 5);
  pos[2] = (y2 - y1) / (2 * a);
  pos[1] = 0.5 * (y1 + y2);
  pos[0] = scaling_.si(m, 0) + p_.model.ifm_x_at_y_m * pos[2];
  vel[2] = (vy2 - vy1) / (2 * a);
  vel[1] = 0.5 * (vy1 + vy2);
  vel[0] = scaling_.si(m, 3) + p_.model.ifm_x_at_y_m * vel[2];
  for (int i = 0; i < 3; ++i) {
    pos[3 + i] = 0.0;
    for (int j = 0; j < 3; ++j) pos[3 + i] += dist_inverse_(i, j) * scaling_.si(m, 6 + static_cast<std::size_t>(j));
  }
}

void StageControl::step(const Measurement& m, Command& out) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  double pos[6], vel[3], r[6];
  dofs(m, pos, vel);
  for (int i = 0; i < 6; ++i) r[i] = axis_reference(reference_, i, t);
  // Horizontal: u = -Kh [e; v; integral e].
  double e_h[9], e_v[9], iq[3], id[3];
  for (int i = 0; i < 3; ++i) {
    e_h[i] = pos[i] - r[i];
    e_h[3 + i] = vel[i];
    e_h[6 + i] = int_h_[static_cast<std::size_t>(i)];
  }
  // Vertical: velocities estimated, x2^ = b + L x1; u = -Kv [e; x2^; integral e] + u*.
  double x2[3];
  for (int i = 0; i < 3; ++i) {
    x2[i] = b_[static_cast<std::size_t>(i)];
    for (int j = 0; j < 3; ++j) x2[i] += d_.L(i, j) * pos[3 + j];
    e_v[i] = pos[3 + i] - r[3 + i];
    e_v[3 + i] = x2[i];
    e_v[6 + i] = int_v_[static_cast<std::size_t>(i)];
  }
  for (int k = 0; k < 3; ++k) {
    iq[k] = 0.0;
    id[k] = 0.0;
    for (int j = 0; j < 9; ++j) {
      iq[k] -= d_.Kh(k, j) * e_h[j];
      id[k] -= d_.Kv(k, j) * e_v[j];
    }
  }
  // (28): u* = -pinv(B) A X*, the currents that hold the springs at the set point.
  // Here B's lower block is square and invertible, so pinv(B) A X* = B2^-1 (A21 X*).
  double ax[3];
  for (int i = 0; i < 3; ++i) {
    ax[i] = 0.0;
    for (int j = 0; j < 3; ++j) ax[i] += d_.Av(3 + i, j) * r[3 + j];
  }
  for (int k = 0; k < 3; ++k) {
    double u_star = 0.0;
    for (int i = 0; i < 3; ++i) u_star -= u_star_map_(k, i) * ax[i];
    id[k] += u_star;
  }
  for (int i = 0; i < 3; ++i) {
    int_h_[static_cast<std::size_t>(i)] += period_s_ * e_h[i];
    int_v_[static_cast<std::size_t>(i)] += period_s_ * e_v[i];
  }
  // The estimator's b, driven by the measured x1 and the currents it commands.
  std::array<double, 3> b_next{};
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    for (int j = 0; j < 3; ++j) v += d_.obs_Phi(i, j) * b_[static_cast<std::size_t>(j)];
    for (int j = 0; j < 3; ++j) v += d_.obs_Gamma(i, j) * pos[3 + j] + d_.obs_Gamma(i, 3 + j) * id[j];
    b_next[static_cast<std::size_t>(i)] = v;
  }
  b_ = b_next;
  // Commutation at the measured in-plane positions and gaps.
  const StageModel& md = p_.model;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& mp = md.motors[k];
    const double s = k < 2 ? pos[1] + mp[0] * pos[2] : pos[0] - mp[1] * pos[2];
    const double gap = md.nominal_gap_m + pos[3] + mp[1] * pos[4] - mp[0] * pos[5];
    double abc[3];
    commutate(md, iq[k], id[k], s, gap, p_.gap_compensation, abc);
    for (std::size_t j = 0; j < 3; ++j) out.values[3 * k + j] = scaling_.clamp(3 * k + j, abc[j]);
  }
  out.count = 9;
  out.reference_count = 0;  // six axes, recorded by the plant's truth and the scenario's reference
  out.signal_count = 3;
  for (int i = 0; i < 3; ++i) out.signals[static_cast<std::size_t>(i)] = x2[i];
}

void StageControl::initialize_bumpless(const Measurement& m) noexcept {
  double pos[6], vel[3];
  dofs(m, pos, vel);
  // At rest: x2^ = 0, so b = -L x1; integrals from zero.
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    for (int j = 0; j < 3; ++j) v -= d_.L(i, j) * pos[3 + j];
    b_[static_cast<std::size_t>(i)] = v;
  }
  int_h_.fill(0.0);
  int_v_.fill(0.0);
}

}  // namespace hilnet
