// The plant's command checks, watchdog, contact and integration.
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hilnet {
namespace {

struct Fixture : ::testing::Test {
  BearingPlant plant{BearingParams{}};
  SessionSettings settings{5000.0, 1000, 0.002, 0.0};  // watchdog: 10 samples
  PlantSession session{plant, settings};

  Command command(uint64_t seq, double i1, double i2) {
    Command c;
    c.seq = seq;
    c.count = 2;
    c.values[0] = i1;
    c.values[1] = i2;
    return c;
  }
  void sample(uint64_t k) {
    session.advance_to(static_cast<double>(k) * session.period_s());
    session.take_sample(k);
  }
};

TEST_F(Fixture, RejectsNanInfAndWrongChannelCount) {
  sample(0);
  EXPECT_EQ(session.offer(command(0, std::nan(""), 0.2), 1e-5), CommandOutcome::kRejected);
  EXPECT_EQ(session.offer(command(0, 0.2, std::numeric_limits<double>::infinity()), 1e-5), CommandOutcome::kRejected);
  Command three = command(0, 0.2, 0.2);
  three.count = 3;
  EXPECT_EQ(session.offer(three, 1e-5), CommandOutcome::kRejected);
  EXPECT_EQ(session.offer(command(5, 0.2, 0.2), 1e-5), CommandOutcome::kRejected);  // answers a future sample
  EXPECT_EQ(session.counters().rejected_commands, 4u);
  // The plant keeps its data: still at the operating point.
  EXPECT_NEAR(session.logged(0).applied_at_sample(0), 0.2, 1e-3);
}

TEST_F(Fixture, ClampsAtActuatorLimitAndCounts) {
  sample(0);
  EXPECT_EQ(session.offer(command(0, 5.0, -5.0), 1e-5), CommandOutcome::kApplied);
  EXPECT_EQ(session.counters().clamped_commands, 1u);
  EXPECT_NEAR(session.logged(0).applied(0), plant.current_limit_a(), 1e-12);
  EXPECT_NEAR(session.logged(0).applied(1), -plant.current_limit_a(), 1e-12);  // symmetric limit
}

TEST_F(Fixture, DropsCommandsOlderThanApplied) {
  sample(0);
  sample(1);
  EXPECT_EQ(session.offer(command(1, 0.2, 0.2), 2.1e-4), CommandOutcome::kApplied);
  EXPECT_EQ(session.offer(command(0, 0.2, 0.2), 2.2e-4), CommandOutcome::kStale);
  EXPECT_EQ(session.counters().stale_commands, 1u);
  EXPECT_EQ(session.logged(1).latency_ns(), 10000);  // applied 10 us after t_1
  EXPECT_EQ(session.logged(0).latency_ns(), -1);
}

TEST_F(Fixture, AppliesTheDacQuantisedCurrent) {
  sample(0);
  session.offer(command(0, 0.2, 0.2), 0.0);
  const double lsb = 0.127 * 20.0 / 4096.0;
  EXPECT_NEAR(session.logged(0).applied(0), std::round(0.2 / lsb) * lsb, 1e-15);
}

TEST_F(Fixture, WatchdogTurnsCoilsOffAfterTimeout) {
  sample(0);
  session.offer(command(0, 0.2, 0.2), 0.0);
  for (uint64_t k = 1; k <= 9; ++k) {
    sample(k);
    EXPECT_FALSE(session.safe()) << k;
  }
  sample(10);  // 10 samples = 2 ms without a valid command
  EXPECT_TRUE(session.safe());
  EXPECT_EQ(session.counters().watchdog_trips, 1u);
  EXPECT_NEAR(session.counters().watchdog_trip_s, 0.002, 1e-12);
  EXPECT_DOUBLE_EQ(session.logged(10).applied_at_sample(0), 0.0);
  EXPECT_EQ(session.offer(command(10, 0.2, 0.2), 0.00201), CommandOutcome::kIgnoredInSafeState);
}

TEST_F(Fixture, TargetStopsAtThePoleFaceAndReportsContact) {
  // Coil 2 full on, coil 1 off: the target is pulled onto actuator 2's face.
  uint64_t k = 0;
  sample(k);
  for (; k < 200; ++k) {
    if (k > 0) sample(k);
    session.offer(command(k, 0.0, 1.2), static_cast<double>(k) * session.period_s());
  }
  EXPECT_GT(session.counters().contact_samples, 0u);
  EXPECT_GT(session.counters().first_contact_s, 0.0);
  EXPECT_NEAR(session.logged(199).truth(0), 260e-6, 1e-12);  // at the face, not through it
}

TEST_F(Fixture, IntegrationStepIsFineEnough) {
  // The shipped integrator (exact current, RK4 at T/4) agrees with a plain RK4 a
  // hundred times finer.
  BearingParams p;
  p.initial_position_m = 1e-6;
  BearingPlant a_plant(p);
  SessionSettings s = settings;
  s.watchdog_timeout_s = 10;
  PlantSession coarse(a_plant, s);
  p.integrator = BearingParams::Integrator::kRk4;
  p.substeps = 400;
  BearingPlant b_plant(p);
  PlantSession fine(b_plant, s);
  coarse.advance_to(0.01);
  fine.advance_to(0.01);
  coarse.take_sample(50);
  fine.take_sample(50);
  EXPECT_NEAR(coarse.logged(50).truth(0), fine.logged(50).truth(0), 1e-6 * std::fabs(fine.logged(50).truth(0)));
  EXPECT_GT(fine.logged(50).truth(0), 1e-6);  // unstable: it moved away
}

// Safety policy: hold the last command for N samples, then the safe state,
// logged; the watchdog stays the last resort.
TEST(SafetyPolicy, HoldsTheLastCommandForNSamplesThenGoesSafe) {
  const BearingPlant plant{BearingParams{}};
  SessionSettings settings{5000.0, 1000, 0.02, 0.0};
  settings.hold_last_command_samples = 5;
  PlantSession session(plant, settings);
  Command c;
  c.count = 2;
  c.values = {0.25, 0.15};
  for (uint64_t k = 0; k < 20; ++k) {
    session.advance_to(static_cast<double>(k) * session.period_s());
    session.take_sample(k);
    if (k < 3) {  // three answers, then silence
      c.seq = k;
      ASSERT_EQ(session.offer(c, static_cast<double>(k) * session.period_s()), CommandOutcome::kApplied);
    }
    if (k < 7) {
      EXPECT_FALSE(session.safe()) << k;
      EXPECT_NEAR(session.applied()[0], 0.25, 1e-3) << k;  // held
    }
  }
  EXPECT_TRUE(session.safe());
  EXPECT_EQ(session.applied()[0], 0.0);  // coils off
  EXPECT_EQ(session.counters().hold_expiries, 1u);
  EXPECT_EQ(session.counters().watchdog_trips, 0u);
  ASSERT_EQ(session.transitions().size(), 2u);
  EXPECT_EQ(session.transitions()[0].to, StateTransition::To::kRunning);
  EXPECT_EQ(session.transitions()[1].to, StateTransition::To::kSafe);
  EXPECT_EQ(session.transitions()[1].why, StateTransition::Why::kHoldExpired);
  EXPECT_NEAR(session.transitions()[1].t_s, 7 * session.period_s(), 1e-12);  // last command at sample 2, + 5
}

TEST(SafetyPolicy, WithoutAPolicyTheWatchdogDecides) {
  const BearingPlant plant{BearingParams{}};
  PlantSession session(plant, SessionSettings{5000.0, 1000, 0.002, 0.0});
  Command c;
  c.count = 2;
  c.values = {0.2, 0.2};
  c.seq = 0;
  session.take_sample(0);
  session.offer(c, 0.0);
  for (uint64_t k = 1; k < 20; ++k) {
    session.advance_to(static_cast<double>(k) * session.period_s());
    session.take_sample(k);
  }
  EXPECT_EQ(session.counters().watchdog_trips, 1u);
  ASSERT_EQ(session.transitions().size(), 2u);
  EXPECT_EQ(session.transitions()[1].why, StateTransition::Why::kWatchdog);
}

// The plant applies commands only from the controller ids the run declares;
// the check off (safety.accept_undeclared_controllers), any id is applied.
TEST(DeclaredControllers, ACommandFromAnUndeclaredIdIsForeignAndNeverApplied) {
  const BearingPlant plant{BearingParams{}};
  for (const bool declared : {true, false}) {
    SessionSettings settings{5000.0, 1000, 0.002, 0.0};
    if (declared) settings.declared_controller_ids = {1, 2};
    PlantSession session(plant, settings);
    session.take_sample(0);
    Command c;
    c.count = 2;
    c.values = {3.0, 0.0};  // the rotor to a face
    c.seq = 0;
    c.controller_id = 666;
    c.strength = 1u << 30;
    EXPECT_EQ(session.offer(c, 1e-5), declared ? CommandOutcome::kForeign : CommandOutcome::kApplied);
    EXPECT_EQ(session.counters().foreign_commands, declared ? 1u : 0u);
    c.controller_id = 1;
    c.values = {0.2, 0.2};
    EXPECT_EQ(session.offer(c, 2e-5), declared ? CommandOutcome::kApplied : CommandOutcome::kNotOwner);  // 666 owns it then
  }
}

// A ring log (log.keep_last_s) keeps the last N samples, and the whole run's
// deadline misses and latency equal those of a log that kept every sample.
TEST(RingLog, KeepsTheLastSamplesAndCountsTheWholeRun) {
  const BearingPlant plant{BearingParams{}};
  SessionSettings full_settings{5000.0, 1000, 10.0, 0.0};
  SessionSettings ring_settings = full_settings;
  ring_settings.log_samples = 100;
  PlantSession full(plant, full_settings), ring(plant, ring_settings);
  Command c;
  c.count = 2;
  c.values = {0.2, 0.2};
  for (uint64_t k = 0; k < 1000; ++k) {
    for (PlantSession* s : {&full, &ring}) {
      s->advance_to(static_cast<double>(k) * s->period_s());
      s->take_sample(k);
      if (k % 7 == 3) continue;  // unanswered
      c.seq = k;
      // Latencies 10-300 us: those above the 200 us period are misses too.
      s->offer(c, static_cast<double>(k) * s->period_s() + 1e-5 * static_cast<double>(1 + (k * 13) % 30));
    }
  }
  EXPECT_EQ(ring.log_rows(), 100u);
  EXPECT_EQ(ring.first_logged_sample(), 900u);
  for (uint64_t k = 900; k < 1000; ++k) {
    EXPECT_DOUBLE_EQ(ring.logged(k).t_s(), full.logged(k).t_s()) << k;
    EXPECT_EQ(ring.logged(k).latency_ns(), full.logged(k).latency_ns()) << k;
  }
  EXPECT_GT(full.deadline_misses(), 200u);
  EXPECT_EQ(ring.deadline_misses(), full.deadline_misses());
  const LatencyTally a = full.whole_run_latency(), b = ring.whole_run_latency();
  EXPECT_EQ(b.samples(), 1000u);
  EXPECT_EQ(b.answered(), a.answered());
  EXPECT_DOUBLE_EQ(b.quantile_us(0.5), a.quantile_us(0.5));
  EXPECT_DOUBLE_EQ(b.quantile_us(0.99), a.quantile_us(0.99));
  EXPECT_DOUBLE_EQ(b.max_us(), 300.0);
  EXPECT_NEAR(b.quantile_us(0.5), 160.0, 10.0);  // latencies spread evenly over 10-300 us
}

}  // namespace
}  // namespace hilnet
