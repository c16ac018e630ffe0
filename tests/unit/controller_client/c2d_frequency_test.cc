// Tustin, pole-zero matching, frequency response and margins against textbook cases.
#include "controller_client/c2d.h"
#include "controller_client/frequency.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::design {
namespace {

TEST(Tustin, IntegratorIsTheTrapezoidalRule) {
  // 1/s -> (T/2)(z + 1)/(z - 1)
  const double T = 0.01;
  const auto d = ss2tf(c2d_tustin(tf2ss({{1.0}, {1.0, 0.0}, 0.0}), T));
  ASSERT_EQ(d.num.size(), 2u);
  EXPECT_NEAR(d.num[0] / d.den[0], T / 2, 1e-15);
  EXPECT_NEAR(d.num[1] / d.den[0], T / 2, 1e-15);
  EXPECT_NEAR(d.den[1] / d.den[0], -1.0, 1e-15);
}

TEST(Tustin, PrewarpMatchesTheResponseAtItsFrequency) {
  const TransferFunction c{{1.0}, {1.0, 2.0 * 300.0 * 0.1, 300.0 * 300.0}, 0.0};  // 300 rad/s, zeta 0.1
  const double T = 1.0 / 2000.0, w0 = 300.0;
  const StateSpace d = c2d_tustin(tf2ss(c), T, w0);
  TransferFunction dt = ss2tf(d);
  EXPECT_LT(std::abs(freqresp(dt, w0) - freqresp(c, w0)), 1e-9 * std::abs(freqresp(c, w0)));
  const TransferFunction plain = ss2tf(c2d_tustin(tf2ss(c), T));
  EXPECT_GT(std::abs(freqresp(plain, w0) - freqresp(c, w0)), 1e-3 * std::abs(freqresp(c, w0)));
}

TEST(Matched, MapsPolesZerosAndDcGain) {
  // (s + 162.231)/(s + 2433.467) at 5 kHz: pole e^(-2433.467 T), zero e^(-162.231 T), unit gain at DC ratio.
  const double T = 2e-4;
  const auto d = c2d_matched({{1.0, 162.231}, {1.0, 2433.467}, 0.0}, T);
  ASSERT_EQ(d.num.size(), 2u);
  EXPECT_NEAR(-d.num[1] / d.num[0], std::exp(-162.231 * T), 1e-12);
  EXPECT_NEAR(-d.den[1] / d.den[0], std::exp(-2433.467 * T), 1e-12);
  EXPECT_NEAR(std::abs(evaluate(d, 1.0)), 162.231 / 2433.467, 1e-12);
  // A zero at infinity goes to z = -1.
  const auto p = c2d_matched({{10.0}, {1.0, 10.0}, 0.0}, T);
  ASSERT_EQ(p.num.size(), 2u);
  EXPECT_NEAR(p.num[1] / p.num[0], 1.0, 1e-12);
}

TEST(Margins, ThirdOrderLagTextbook) {
  // L = 4/(s + 1)^3: the phase crosses -180 at sqrt(3) rad/s where |L| = 1/2: GM = 6.02 dB.
  const TransferFunction L{{4.0}, {1.0, 3.0, 3.0, 1.0}, 0.0};
  const Margins m = margins(L);
  ASSERT_TRUE(m.gain_margin_db && m.phase_margin_deg);
  EXPECT_NEAR(*m.phase_crossover_rad_s, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(*m.gain_margin_db, 20 * std::log10(2.0), 1e-6);
  // Gain crossover where (1 + w^2)^(3/2) = 4.
  const double wc = std::sqrt(std::pow(4.0, 2.0 / 3.0) - 1.0);
  EXPECT_NEAR(*m.gain_crossover_rad_s, wc, 1e-6);
  EXPECT_NEAR(*m.phase_margin_deg, 180.0 - 3 * std::atan(wc) * 180 / M_PI, 1e-6);
  EXPECT_NEAR(*m.delay_margin_s, *m.phase_margin_deg * M_PI / 180 / wc, 1e-9);
}

TEST(Margins, IntegratorHasNinetyDegreesAndADelayMarginOfPiOverTwoW) {
  const TransferFunction L{{100.0}, {1.0, 0.0}, 0.0};
  const Margins m = margins(L);
  EXPECT_FALSE(m.gain_margin_db.has_value());  // never reaches -180
  EXPECT_NEAR(*m.phase_margin_deg, 90.0, 1e-9);
  EXPECT_NEAR(*m.delay_margin_s, M_PI / 2 / 100.0, 1e-9);
}

TEST(Margins, DiscreteLoopOfTheBearing) {
  // The thesis's ZOH plant (3.8) with the lead-lag (3.7) and the analogue gains
  // (1.9685e4 V/m into the A/D, 0.127 A/V out of the D/A): the loop the thesis
  // designed for a 100 Hz crossover. It must be stable with positive margins.
  const double T = 2e-4;
  const TransferFunction P = ss2tf(c2d_zoh(tf2ss({{23.913}, {1.0, 0.0, -17080.745}, 0.0}), T));
  const TransferFunction C{poly({0.9743, 0.9874}), poly({0.6147, 1.0}), T};
  auto L = [&](double w) { return 21.02 * 1.9685e4 * 0.127 * freqresp(C, w) * freqresp(P, w); };
  const Margins m = margins(L, 1.0, M_PI / T * 0.999);
  ASSERT_TRUE(m.gain_crossover_rad_s && m.phase_margin_deg);
  EXPECT_NEAR(*m.gain_crossover_rad_s / (2 * M_PI), 100.0, 25.0);  // designed for ~100 Hz
  EXPECT_GT(*m.phase_margin_deg, 20.0);
}

TEST(Margins, ThesisModelPredictsAFourPercentChangeForOneHundredGrams) {
  // |Y/R| at 40 Hz of (3.12) on the linear model (3.5), lead in the feedback
  // path: the thesis's own model gives +3.9 % for +100 g (it measured about 8 %).
  const double T = 2e-4, w = 2 * M_PI * 40;
  auto closed_loop = [&](double m) {
    const TransferFunction P = ss2tf(c2d_zoh(tf2ss({{23.913 * 1.15 / m}, {1, 0, -17080.745 * 1.15 / m}, 0.0}), T));
    const double a = 0.9601, b = 0.965508, c = 0.481909, kl = (1 - c) / (1 - b), klag = 25 / kl;
    const TransferFunction lag{{klag, -klag * a}, {1, -1}, T}, lead{{kl, -kl * b}, {1, -c}, T};
    const auto Lg = freqresp(lag, w), Ld = freqresp(lead, w), Pv = freqresp(P, w) * 0.127 * 1.9685e4;
    return std::abs(Lg * Pv / (1.0 + Lg * Pv * Ld));
  };
  EXPECT_NEAR(closed_loop(1.15), 0.893, 1e-3);
  EXPECT_NEAR(closed_loop(1.25) / closed_loop(1.15) - 1.0, 0.039, 1e-3);
}

}  // namespace
}  // namespace hilnet::design
