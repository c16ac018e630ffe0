#include "controller_client/mimo_lead_lag.h"

#include "controller_client/bearing_control.h"

#include <Eigen/Dense>

#include <stdexcept>

namespace hilnet {

MimoLeadLag::MimoLeadLag(const MimoLeadLagParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant)
    : p_(p), reference_(reference), scaling_(plant) {
  const std::size_t n_loops = p.loops.size(), n_y = plant.measurements.size(), n_u = plant.commands.size();
  require_fit(p.output_transform.size() == n_loops, "output_transform has " + std::to_string(p.output_transform.size()) +
                                                         " rows for " + std::to_string(n_loops) + " loops");
  for (const auto& row : p.output_transform) {
    require_fit(row.size() == n_y, "output_transform rows need " + std::to_string(n_y) + " columns (the plant's measurements)");
  }
  require_fit(p.input_transform.size() == n_u, "input_transform needs " + std::to_string(n_u) + " rows (the plant's commands)");
  for (const auto& row : p.input_transform) {
    require_fit(row.size() == n_loops, "input_transform rows need " + std::to_string(n_loops) + " columns (the loops)");
  }
  require_fit(p.reference_channel < n_y, "reference_channel " + std::to_string(p.reference_channel) + " is not a measurement");
  require_fit(n_loops == n_u, "bumpless transfer needs as many loops as commands");
  Eigen::MatrixXd Ti(n_u, n_loops);
  for (std::size_t i = 0; i < n_u; ++i) {
    for (std::size_t j = 0; j < n_loops; ++j) Ti(i, j) = p.input_transform[i][j];
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(Ti);
  if (!lu.isInvertible()) throw std::invalid_argument("input_transform is singular");
  const Eigen::MatrixXd inv = lu.inverse();
  input_inverse_.assign(n_loops, std::vector<double>(n_u));
  for (std::size_t i = 0; i < n_loops; ++i) {
    for (std::size_t j = 0; j < n_u; ++j) input_inverse_[i][j] = inv(i, j);
  }
  for (const auto& l : p.loops) loops_.emplace_back(l);
}

double MimoLeadLag::loop_signals(const Measurement& m, double t, std::array<double, kMaxChannels>& r,
                                 std::array<double, kMaxChannels>& y) const noexcept {
  const double ref = reference_at(reference_, t);
  for (std::size_t i = 0; i < loops_.size(); ++i) {
    r[i] = p_.output_transform[i][p_.reference_channel] * ref;
    y[i] = 0.0;
    for (std::size_t j = 0; j < scaling_.measurements; ++j) y[i] += p_.output_transform[i][j] * scaling_.si(m, j);
  }
  return ref;
}

void MimoLeadLag::step(const Measurement& m, Command& out) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  std::array<double, kMaxChannels> r{}, y{}, v{};
  const double ref = loop_signals(m, t, r, y);
  for (std::size_t i = 0; i < loops_.size(); ++i) v[i] = loops_[i].step(r[i], y[i]);
  out.count = static_cast<uint32_t>(scaling_.commands);
  for (std::size_t j = 0; j < scaling_.commands; ++j) {
    double u = 0.0;
    for (std::size_t i = 0; i < loops_.size(); ++i) u += p_.input_transform[j][i] * v[i];
    out.values[j] = scaling_.clamp(j, u);
  }
  out.reference_count = static_cast<uint32_t>(scaling_.measurements);
  for (std::size_t j = 0; j < scaling_.measurements && j < kMaxReferences; ++j) {
    out.reference[j] = j == p_.reference_channel ? ref : 0.0;
  }
  out.signal_count = static_cast<uint32_t>(std::min(loops_.size(), kMaxSignals));
  for (std::size_t i = 0; i < out.signal_count; ++i) out.signals[i] = v[i];
}

void MimoLeadLag::initialize_bumpless(const Measurement& m) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  std::array<double, kMaxChannels> r{}, y{};
  loop_signals(m, t, r, y);
  // The loop outputs that reproduce what the plant applies now (zero from rest).
  const bool commanded = m.applied_seq != kNoSeq && m.applied_count >= scaling_.commands;
  for (std::size_t i = 0; i < loops_.size(); ++i) {
    double v = 0.0;
    for (std::size_t j = 0; commanded && j < scaling_.commands; ++j) v += input_inverse_[i][j] * m.applied[j];
    loops_[i].initialize_bumpless(r[i], y[i], v);
  }
}

}  // namespace hilnet
