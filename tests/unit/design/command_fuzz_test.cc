// The plant under a stream of corrupted commands: NaN, Inf, huge values,
// wrong counts, stale, duplicated, future and reordered sequence numbers,
// around the valid answers of a real controller, for a minute of 5 kHz
// samples. No invalid value may ever reach the actuators, and the bearing
// must keep levitating.
#include "controller_client/controller_core.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace hilnet {
namespace {

TEST(CommandFuzz, OneMinuteOfCorruptedCommandsNeverReachesTheActuators) {
  const BearingPlant plant{BearingParams{}};
  const uint64_t samples = 5000 * 60;
  SessionSettings settings{5000.0, 1, 0.02, 0.5};
  PlantSession session(plant, settings);
  const PlantDescriptor d = plant.descriptor("bearing", 5000.0);
  ControllerSettings cs;
  cs.reference.kind = ReferenceSettings::Kind::kSine;
  ControllerCore core(cs, d);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> kind(0, 9);
  const double lo = d.commands[0].min_value, hi = d.commands[0].max_value;
  Command c, last_valid, older;
  uint64_t invalid_sent = 0, rejected_expected = 0, clamped_expected = 0;
  double max_abs_position = 0.0;
  // What the actuators hold is always finite and within the channel's range.
  const auto check_applied = [&](uint64_t k) {
    for (int j = 0; j < 2; ++j) {
      const double a = session.applied()[static_cast<std::size_t>(j)];
      ASSERT_TRUE(std::isfinite(a)) << k;
      ASSERT_GE(a, lo - 1e-12) << k;
      ASSERT_LE(a, hi + 1e-12) << k;
    }
  };
  for (uint64_t k = 0; k < samples; ++k) {
    const double t_k = static_cast<double>(k) * session.period_s();
    session.advance_to(t_k);
    const Measurement& m = session.take_sample(k);
    if (k == 0) core.initialize_bumpless(m);
    older = last_valid;
    core.step(m, c);
    last_valid = c;
    // Now and then a huge but finite value first: it is clamped to the
    // amplifier's limit and applied for this sample, and the controller's own
    // answer that follows is stale. The loop must ride through it.
    if (k % 100 == 50) {
      Command huge = c;
      huge.values[0] = 1e300;
      session.offer(huge, t_k + 5e-6);
      ++clamped_expected;
      check_applied(k);
    }
    session.offer(c, t_k + 10e-6);
    check_applied(k);
    // Then up to three corrupted commands, of random kinds.
    const int n_bad = kind(rng) % 4;
    for (int b = 0; b < n_bad; ++b) {
      Command bad = c;  // a duplicate of the valid answer: stale
      switch (kind(rng)) {
        case 0: bad.values[0] = std::nan(""); ++rejected_expected; break;
        case 1: bad.values[1] = -std::numeric_limits<double>::infinity(); ++rejected_expected; break;
        case 2: bad.values[0] = 1e300; break;                 // stale before it could be clamped
        case 3: bad.count = 1; ++rejected_expected; break;
        case 4: bad.count = 17 % kMaxChannels; ++rejected_expected; break;
        case 5: bad.seq = k + 1 + static_cast<uint64_t>(kind(rng)); ++rejected_expected; break;  // answers no sample yet
        case 6: bad = older; break;                           // reordered: last sample's answer after this one's
        case 7: bad.values[1] = std::numeric_limits<double>::quiet_NaN(); bad.seq = k + 1; ++rejected_expected; break;
        default: break;                                       // duplicated
      }
      ++invalid_sent;
      session.offer(bad, t_k + 20e-6 + 1e-6 * b);
      check_applied(k);
    }
    max_abs_position = std::max(max_abs_position, std::fabs(m.counts[0] * d.measurements[0].si_per_count));
  }
  const SessionCounters& n = session.counters();
  EXPECT_FALSE(session.safe());
  EXPECT_EQ(n.contact_samples, 0u);
  EXPECT_LT(max_abs_position, 100e-6);  // the 50 um sine and the pulses' kicks
  EXPECT_EQ(n.rejected_commands, rejected_expected);
  EXPECT_EQ(n.clamped_commands, clamped_expected);
  EXPECT_EQ(n.stale_commands, invalid_sent - rejected_expected + clamped_expected);
  EXPECT_GT(invalid_sent, samples);  // about 1.5 per sample
}

}  // namespace
}  // namespace hilnet
