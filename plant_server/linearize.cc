#include "plant_server/linearize.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

LinearModel linearize(const PlantModel& model, const StateVector& x0, const ChannelValues& command0) {
  const auto n = static_cast<Eigen::Index>(model.state_size());
  const auto m = static_cast<Eigen::Index>(model.command_size());
  const auto p = static_cast<Eigen::Index>(model.measurement_size());
  LinearModel lin;
  lin.A.resize(n, n);
  lin.B.resize(n, m);
  lin.C.resize(p, n);
  lin.D.resize(p, m);
  auto f = [&](const StateVector& x, const ChannelValues& u, Eigen::VectorXd& xdot, Eigen::VectorXd& y) {
    ChannelValues held{};
    model.hold_exact(u, held);
    StateVector d{};
    model.derivatives(0.0, x, held, d);
    std::array<double, kMaxChannels> ys{};
    model.sensed_si(x, ys.data());
    xdot = Eigen::Map<const Eigen::VectorXd>(d.data(), n);
    y = Eigen::Map<const Eigen::VectorXd>(ys.data(), p);
  };
  Eigen::VectorXd fp, fm, yp, ym;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(std::fabs(x0[j]), 1e-3);
    StateVector xp = x0, xm = x0;
    xp[j] += h;
    xm[j] -= h;
    f(xp, command0, fp, yp);
    f(xm, command0, fm, ym);
    lin.A.col(j) = (fp - fm) / (2 * h);
    lin.C.col(j) = (yp - ym) / (2 * h);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const double h = 1e-6 * std::max(std::fabs(command0[j]), 1e-3);
    ChannelValues up = command0, um = command0;
    up[j] += h;
    um[j] -= h;
    f(x0, up, fp, yp);
    f(x0, um, fm, ym);
    lin.B.col(j) = (fp - fm) / (2 * h);
    lin.D.col(j) = (yp - ym) / (2 * h);
  }
  // Keep the active states only.
  const std::vector<bool> active = model.active_states();
  const std::vector<std::string> names = model.state_names();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (active[static_cast<std::size_t>(i)]) {
      keep.push_back(i);
      lin.states.push_back(names[static_cast<std::size_t>(i)]);
    }
  }
  const auto k = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd A(k, k), B(k, m), C(p, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) A(i, j) = lin.A(keep[i], keep[j]);
    B.row(i) = lin.B.row(keep[i]);
    C.col(i) = lin.C.col(keep[i]);
  }
  lin.A = A;
  lin.B = B;
  lin.C = C;
  const PlantDescriptor d = model.descriptor("", 1.0);
  for (const auto& c : d.commands) lin.inputs.push_back(c.name + "_" + c.unit);
  for (const auto& c : d.measurements) lin.outputs.push_back(c.name + "_" + c.unit);
  return lin;
}

LinearModel linearize_at_operating_point(const PlantModel& model) {
  StateVector x0{};
  model.initial_state(x0);
  ChannelValues u0{};
  const PlantDescriptor d = model.descriptor("", 1.0);
  for (std::size_t j = 0; j < d.commands.size(); ++j) u0[j] = d.commands[j].operating_value;
  return linearize(model, x0, u0);
}

}  // namespace hilnet
