// Whose fault a stall was, from the detector's records
// (analysis/stall_attribution.h): each cause from records that show it.
#include "analysis/stall_attribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

namespace hilnet {
namespace {

constexpr int64_t kPeriod = 200'000;  // 5 kHz
constexpr int64_t kMs = 1'000'000;

// A run of 1 s: canaries on CPUs 0 and 1, the controller's loop on CPU 1,
// its run delay read every millisecond (delay_at gives the cumulative value).
StallInputs run_on_cpu1(const std::function<int64_t(int64_t)>& delay_at) {
  StallInputs in;
  in.period_ns = kPeriod;
  in.canary_resolution_ns = 100'000;
  in.canaries_realtime = true;
  in.canary_cpus = {{0, true, 99, true, 5000, 0, 0}, {1, true, 99, true, 5000, 0, 0}};
  WatchedThread loop{"controller", 10, 10, {}, false};
  for (int64_t t = 0; t <= 1000 * kMs; t += kMs) loop.samples.push_back({t, delay_at(t), 1});
  in.loop_threads.push_back(loop);
  return in;
}

// 100 unanswered samples from 500 ms on: the loop was gone for 20 ms.
void miss_twenty_ms(StallInputs& in) {
  for (uint64_t k = 2500; k < 2600; ++k) in.late_samples.push_back({k, static_cast<int64_t>(k) * kPeriod, -1});
}

TEST(StallAttribution, ACanaryGapOnTheLoopsCpuAsLongAsTheStallIsTheHosts) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  miss_twenty_ms(in);
  in.canary_gaps = {{1, 500 * kMs, 20 * kMs}};
  const StallAttribution a = attribute_stalls(in);
  EXPECT_EQ(a.miss_count(StallCause::kHost), 100u);
  ASSERT_EQ(a.episodes.size(), 1u);
  EXPECT_EQ(a.episodes[0].canary_cpu, 1);
}

TEST(StallAttribution, ALoopThatRanThroughTheCanarysGapHeldTheCpuItself) {
  // The loop's run time grows one for one through 500-520 ms: it spun there.
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  for (auto& s : in.loop_threads[0].samples) s.run_ns = std::clamp<int64_t>(s.t_ns - 500 * kMs, 0, 20 * kMs);
  miss_twenty_ms(in);
  in.canary_gaps = {{1, 500 * kMs, 20 * kMs}};
  const StallAttribution a = attribute_stalls(in);
  EXPECT_EQ(a.miss_count(StallCause::kProduct), 100u);
  EXPECT_TRUE(a.episodes[0].loop_held_cpu);
}

TEST(StallAttribution, AGapOnAnotherCpuOrAShortOneIsNotProof) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  miss_twenty_ms(in);
  in.canary_gaps = {{0, 500 * kMs, 20 * kMs}, {1, 505 * kMs, 2 * kMs}};
  EXPECT_EQ(attribute_stalls(in).miss_count(StallCause::kProduct), 100u);
}

TEST(StallAttribution, CanariesWithoutRealTimePriorityProveNothing) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  miss_twenty_ms(in);
  in.canary_gaps = {{1, 500 * kMs, 20 * kMs}};
  in.canaries_realtime = false;
  EXPECT_EQ(attribute_stalls(in).miss_count(StallCause::kProduct), 100u);
}

TEST(StallAttribution, RunDelayWithoutACanaryGapIsTheSchedulers) {
  // 15 ms of waiting runnable between 500 and 520 ms.
  StallInputs in = run_on_cpu1([](int64_t t) { return std::clamp<int64_t>(t - 500 * kMs, 0, 15 * kMs); });
  miss_twenty_ms(in);
  const StallAttribution a = attribute_stalls(in);
  EXPECT_EQ(a.miss_count(StallCause::kScheduler), 100u);
  EXPECT_GE(a.episodes[0].run_delay_ns, 14 * kMs);
}

TEST(StallAttribution, NeitherIsTheProductsAndAShortMissIsUnattributed) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  miss_twenty_ms(in);
  in.late_samples.push_back({4000, 4000 * kPeriod, kPeriod + 30'000});  // 30 us late: below the canaries' sight
  const StallAttribution a = attribute_stalls(in);
  EXPECT_EQ(a.miss_count(StallCause::kProduct), 100u);
  EXPECT_EQ(a.miss_count(StallCause::kUnattributed), 1u);
  EXPECT_EQ(a.episodes.size(), 2u);
}

TEST(StallAttribution, AWatchdogTripIsJudgedOverTheControllersSilence) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  in.trips = {{500 * kMs, 520 * kMs}};
  in.canary_gaps = {{1, 499 * kMs, 80 * kMs}};
  EXPECT_EQ(attribute_stalls(in).trip_count(StallCause::kHost), 1u);
  in.canary_gaps.clear();
  EXPECT_EQ(attribute_stalls(in).trip_count(StallCause::kProduct), 1u);
}

TEST(StallAttribution, SamplesAfterATripAreItsConsequenceNotStallsOfTheirOwn) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  for (uint64_t k = 2500; k < 5000; ++k) in.late_samples.push_back({k, static_cast<int64_t>(k) * kPeriod, -1});
  in.trips = {{500 * kMs, 520 * kMs}};
  in.canary_gaps = {{1, 499 * kMs, 80 * kMs}};
  const StallAttribution a = attribute_stalls(in);
  EXPECT_EQ(a.miss_count(StallCause::kHost), 100u);  // 500-520 ms, before the trip
  EXPECT_EQ(a.misses_after_trip, 2400u);
  EXPECT_EQ(a.trip_count(StallCause::kHost), 1u);
}

TEST(StallAttribution, TheSummaryCountsEveryCause) {
  StallInputs in = run_on_cpu1([](int64_t) { return 0; });
  miss_twenty_ms(in);
  const nlohmann::json j = stall_attribution_json(in, attribute_stalls(in));
  EXPECT_EQ(j["misses_by_cause"]["product"], 100);
  EXPECT_EQ(j["misses_by_cause"]["host"], 0);
  EXPECT_EQ(j["trips_by_cause"].size(), 4u);
  EXPECT_EQ(j["detector"]["canaries"].size(), 2u);
}

}  // namespace
}  // namespace hilnet
