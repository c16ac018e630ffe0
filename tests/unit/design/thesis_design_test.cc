// The bearing's design numbers of Salvatore (1998) ch. 3, reproduced by our
// ZOH, our transfer functions and our linearisation of the emulated plant.
#include "controller_client/c2d.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/linearize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>

namespace hilnet {
namespace {

constexpr double kT = 1.0 / 5000.0;

design::TransferFunction zoh_tf(const std::vector<double>& num, const std::vector<double>& den) {
  return design::ss2tf(design::c2d_zoh(design::tf2ss({num, den, 0.0}), kT));
}

// Index of a state of a linear model by name.
Eigen::Index at(const LinearModel& lin, const std::string& name) {
  for (std::size_t i = 0; i < lin.states.size(); ++i) {
    if (lin.states[i] == name) return static_cast<Eigen::Index>(i);
  }
  ADD_FAILURE() << "no state " << name;
  return 0;
}

// Root of a first-order polynomial {a, b}: a z + b.
double root1(const std::vector<double>& p) { return -p.back() / p.front(); }

TEST(ThesisDesign, ZohOfLeadReproduces37) {
  // Lead (s + 162.231)/(s + 2433.467) -> (z - 0.9743)/(z - 0.6147), (3.7).
  const auto tf = zoh_tf({1.0, 162.231}, {1.0, 2433.467});
  ASSERT_EQ(tf.num.size(), 2u);
  EXPECT_NEAR(root1(tf.num), 0.9743, 5e-5);
  EXPECT_NEAR(root1(tf.den), 0.6147, 5e-5);
  EXPECT_NEAR(tf.num[0] / tf.den[0], 1.0, 1e-12);  // high-frequency gain kept
}

TEST(ThesisDesign, ZohOfLagReproduces37) {
  // Lag (s + 62.831)/s -> (z - 0.9874)/(z - 1), (3.7).
  const auto tf = zoh_tf({1.0, 62.831}, {1.0, 0.0});
  EXPECT_NEAR(root1(tf.num), 0.9874, 5e-5);
  EXPECT_NEAR(root1(tf.den), 1.0, 1e-12);
}

TEST(ThesisDesign, ZohOfPlantReproduces38) {
  // 23.913/(s^2 - 17080.745) -> 4.783e-7 (z + 1)/(z^2 - 2.001 z + 1), (3.8).
  const auto tf = zoh_tf({23.913}, {1.0, 0.0, -17080.745});
  ASSERT_EQ(tf.num.size(), 2u);
  ASSERT_EQ(tf.den.size(), 3u);
  EXPECT_NEAR(tf.num[0] / tf.den[0] / 4.783e-7, 1.0, 1e-4);
  EXPECT_NEAR(tf.num[1] / tf.num[0], 1.0, 1e-9);
  EXPECT_NEAR(tf.den[1] / tf.den[0], -2.001, 5e-4);
  EXPECT_NEAR(tf.den[2] / tf.den[0], 1.0, 1e-12);
}

TEST(ThesisDesign, LinearisedEmulatedPlantReproduces35) {
  // (3.3) leaves out the flexure and the unmodelled mode; so does this check.
  BearingParams p;
  p.flexure_enabled = false;
  p.mode.enabled = false;
  const BearingPlant plant(p);
  const LinearModel lin = linearize_at_operating_point(plant);
  // Negative stiffness over mass: the open-loop pole s^2 = 17080.745.
  EXPECT_NEAR(lin.A(at(lin, "velocity_m_per_s"), at(lin, "position_m")) / 17080.745, 1.0, 0.005);
  // Input gain with di2 = -di1 = di (3.2): d(xddot)/di2 - d(xddot)/di1 = 23.913.
  const double b = lin.A(at(lin, "velocity_m_per_s"), at(lin, "coil2_current_a")) - lin.A(at(lin, "velocity_m_per_s"), at(lin, "coil1_current_a"));
  EXPECT_NEAR(b / 23.913, 1.0, 0.005);
  // The coils follow the command through the amplifier, unit DC gain.
  EXPECT_NEAR(-lin.B(at(lin, "coil1_current_a"), 0) / lin.A(at(lin, "coil1_current_a"), at(lin, "coil1_current_a")), 1.0, 1e-6);
  // The measured output is the position, unit gain at DC through the RC filter.
  EXPECT_NEAR(-lin.C(0, at(lin, "filter_output_v")) * lin.A(at(lin, "filter_output_v"), at(lin, "position_m")) / lin.A(at(lin, "filter_output_v"), at(lin, "filter_output_v")), 1.0, 1e-6);
}

TEST(ThesisDesign, FlexureEntersAsMinusKOverM) {
  BearingParams with;
  BearingParams without;
  without.flexure_enabled = false;
  const LinearModel a = linearize_at_operating_point(BearingPlant(with));
  const LinearModel b = linearize_at_operating_point(BearingPlant(without));
  EXPECT_NEAR(a.A(at(a, "velocity_m_per_s"), at(a, "position_m")) - b.A(at(b, "velocity_m_per_s"), at(b, "position_m")), -2218.0 / 1.15, 1e-3);
}

TEST(ThesisDesign, StructuralModeShowsAsZerosBelowPoles) {
  BearingParams p;
  p.mode.enabled = true;
  const BearingPlant plant(p);
  const LinearModel lin = linearize_at_operating_point(plant);
  EXPECT_EQ(lin.states.size(), 7u);
  EXPECT_EQ(linearize_at_operating_point(BearingPlant(BearingParams{})).states.size(), 5u);  // mode off: no mode states
  // From the differential current (coil 2 up, coil 1 down, (3.2)) to the position.
  design::StateSpace siso;
  siso.A = lin.A;
  siso.B = lin.B.col(1) - lin.B.col(0);
  siso.C = lin.C.row(0);
  siso.D = Eigen::MatrixXd::Zero(1, 1);
  ASSERT_EQ(lin.outputs[0], "position_m");  // the probe, RC filter included
  const design::TransferFunction tf = design::ss2tf(siso);
  const double w_mode = 2 * M_PI * 270.0;
  // The lightly damped complex pair nearest the mode, among the poles and the zeros.
  auto lightly_damped = [&](const std::vector<double>& poly) {
    std::complex<double> best(0, 0);
    for (const auto& r : design::roots(poly)) {
      if (std::fabs(r.imag()) > 1.0 && std::fabs(std::abs(r) - w_mode) < std::fabs(std::abs(best) - w_mode)) best = r;
    }
    return best;
  };
  const std::complex<double> pole = lightly_damped(tf.den), zero = lightly_damped(tf.num);
  std::cout << "mode pole " << pole << " (" << std::abs(pole) / (2 * M_PI) << " Hz), zero " << zero << " ("
            << std::abs(zero) / (2 * M_PI) << " Hz)\n";
  EXPECT_NEAR(std::abs(pole), w_mode, 0.02 * w_mode);          // the poles at the 270 Hz mode
  EXPECT_LT(-pole.real() / std::abs(pole), 0.1);              // lightly damped
  ASSERT_GT(std::fabs(zero.imag()), 1.0);                      // complex zeros...
  EXPECT_LT(std::abs(zero), std::abs(pole));                   // ...below the poles
  EXPECT_GT(std::abs(zero), 0.3 * std::abs(pole));
  EXPECT_LT(-zero.real() / std::abs(zero), 0.1);
}

TEST(Design, Ss2tfOfKnownSystem) {
  design::StateSpace s;
  s.A = Eigen::Matrix2d{{0, 1}, {-2, -3}};
  s.B = Eigen::Vector2d{0, 1};
  s.C = Eigen::RowVector2d{1, 0};
  s.D = Eigen::MatrixXd::Zero(1, 1);
  const auto tf = design::ss2tf(s);  // 1 / (s^2 + 3 s + 2)
  ASSERT_EQ(tf.num.size(), 1u);
  EXPECT_NEAR(tf.num[0], 1.0, 1e-12);
  EXPECT_NEAR(tf.den[1], 3.0, 1e-12);
  EXPECT_NEAR(tf.den[2], 2.0, 1e-12);
  EXPECT_THROW(design::c2d_zoh(s, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hilnet
