// The converters round and saturate as documented (thesis §2.2, §2.4, §2.6).
#include "sensors/analog.h"
#include "sensors/capacitance_probe.h"
#include "sensors/quantizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::sensors {
namespace {

TEST(Adc, SixteenBitPlusMinusFiveVolts) {
  const Adc adc(16, 5.0);
  EXPECT_DOUBLE_EQ(adc.quantum(), 10.0 / 65536.0);
  EXPECT_EQ(adc.max_code(), 32767);
  EXPECT_EQ(adc.min_code(), -32768);
  EXPECT_EQ(adc.to_code(0.0), 0);
  EXPECT_EQ(adc.to_code(0.49 * adc.quantum()), 0);   // rounds to nearest
  EXPECT_EQ(adc.to_code(0.51 * adc.quantum()), 1);
  EXPECT_EQ(adc.to_code(-1.51 * adc.quantum()), -2);
  EXPECT_EQ(adc.to_code(1.0), 6554);                  // 1 V / 152.59 uV = 6553.6
  bool sat = false;
  EXPECT_EQ(adc.to_code(5.0, &sat), 32767);           // +5 V is one code past full scale
  EXPECT_TRUE(sat);
  EXPECT_EQ(adc.to_code(-7.0, &sat), -32768);
  EXPECT_TRUE(sat);
  EXPECT_EQ(adc.to_code(4.9, &sat), 32113);
  EXPECT_FALSE(sat);
}

TEST(Dac, TwelveBitPlusMinusTenVolts) {
  const Dac dac(12, 10.0);
  EXPECT_DOUBLE_EQ(dac.quantum(), 20.0 / 4096.0);     // 4.883 mV
  EXPECT_EQ(dac.max_code(), 2047);
  EXPECT_EQ(dac.min_code(), -2048);
  EXPECT_DOUBLE_EQ(dac.quantize(1.5748), 323 * dac.quantum());  // 0.2 A / 0.127 A/V
  EXPECT_DOUBLE_EQ(dac.quantize(12.0), 2047 * dac.quantum());
  EXPECT_DOUBLE_EQ(dac.quantize(-12.0), -10.0);
}

TEST(Quantizer, RejectsNonsense) {
  EXPECT_THROW(BipolarQuantizer(1, 1.0), std::invalid_argument);
  EXPECT_THROW(BipolarQuantizer(12, 0.0), std::invalid_argument);
}

TEST(Amplifier, GainLimitAndBandwidth) {
  const CurrentAmplifier amp{0.127, 1.0, 12000.0};
  EXPECT_DOUBLE_EQ(amp.target_a(1.0), 0.127);
  EXPECT_DOUBLE_EQ(amp.target_a(10.0), 1.0);   // saturates at its limit
  EXPECT_DOUBLE_EQ(amp.target_a(-10.0), -1.0);
  // First-order lag: di/dt = 2 pi f (target - i).
  EXPECT_NEAR(amp.derivative(0.0, 1.0), 2 * M_PI * 12000.0 * 0.127, 1e-9);
}

TEST(RcFilter, DivideByTwoAt670Hz) {
  const FirstOrderLag rc{0.5, 670.0};
  EXPECT_DOUBLE_EQ(rc.derivative(2.0, 4.0), 0.0);    // steady state: half the input
  EXPECT_NEAR(rc.pole_rad_s(), 4209.7, 0.1);
}

TEST(CapacitanceProbe, LinearThenRollsOffBelowFullScale) {
  const CapacitanceProbe probe{3.937e4, 305e-6, 280e-6};
  EXPECT_DOUBLE_EQ(probe.volts(100e-6), 3.937);
  EXPECT_DOUBLE_EQ(probe.volts(-254e-6), -3.937e4 * 254e-6);
  const double full = 3.937e4 * 305e-6;
  EXPECT_LT(probe.volts(400e-6), full);
  EXPECT_GT(probe.volts(400e-6), probe.volts(300e-6));            // still monotonic
  EXPECT_LT(probe.volts(300e-6), 3.937e4 * 300e-6);                // sensitivity rolled off
  EXPECT_NEAR(probe.volts(280e-6 + 1e-9) - probe.volts(280e-6), 3.937e4 * 1e-9, 1e-9);  // C1 at the knee
  EXPECT_DOUBLE_EQ(probe.volts(-350e-6), -probe.volts(350e-6));
}

}  // namespace
}  // namespace hilnet::sensors
