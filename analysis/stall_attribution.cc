#include "analysis/stall_attribution.h"

#include <algorithm>
#include <cstdint>
#include <set>

namespace hilnet {

const char* to_string(StallCause c) noexcept {
  switch (c) {
    case StallCause::kHost: return "host";
    case StallCause::kScheduler: return "scheduler";
    case StallCause::kProduct: return "product";
    case StallCause::kUnattributed: return "unattributed";
  }
  return "?";
}

namespace {

// Half the stall: the records are sampled (canaries every period, run delay
// every sampler period), so a full match cannot be asked for; a cause that
// covers less than half did not make the stall.
constexpr double kExplainsFraction = 0.5;

int64_t overlap(int64_t a0, int64_t a1, int64_t b0, int64_t b1) { return std::max<int64_t>(0, std::min(a1, b1) - std::max(a0, b0)); }

// The CPUs one thread ran on around the window: every reading inside it and
// the nearest on either side (the CPU is not read every sample).
std::set<int> cpus_of(const WatchedThread& w, int64_t from_ns, int64_t to_ns) {
  std::set<int> cpus;
  const auto first = std::lower_bound(w.samples.begin(), w.samples.end(), from_ns,
                                      [](const SchedSample& s, int64_t t) { return s.t_ns < t; });
  for (auto before = first; before != w.samples.begin();) {
    if ((--before)->cpu >= 0) {
      cpus.insert(before->cpu);
      break;
    }
  }
  auto it = first;
  for (; it != w.samples.end() && it->t_ns <= to_ns; ++it) {
    if (it->cpu >= 0) cpus.insert(it->cpu);
  }
  for (; it != w.samples.end(); ++it) {
    if (it->cpu >= 0) {
      cpus.insert(it->cpu);
      break;
    }
  }
  return cpus;
}

// The CPUs the loop threads ran on around the window; all CPUs when nothing says.
std::set<int> loop_cpus(const StallInputs& in, int64_t from_ns, int64_t to_ns) {
  std::set<int> cpus;
  for (const WatchedThread& w : in.loop_threads) cpus.merge(cpus_of(w, from_ns, to_ns));
  if (cpus.empty()) {
    for (const CanaryCpu& c : in.canary_cpus) cpus.insert(c.cpu);
  }
  return cpus;
}

// How much a cumulative figure (run delay by default, or run time) grew over
// the window, from the samples that bracket it.
int64_t growth_over(const std::vector<SchedSample>& samples, int64_t from_ns, int64_t to_ns,
                    int64_t SchedSample::*figure = &SchedSample::run_delay_ns) {
  if (samples.empty()) return 0;
  auto after = std::lower_bound(samples.begin(), samples.end(), to_ns,
                                [](const SchedSample& s, int64_t t) { return s.t_ns < t; });
  if (after == samples.end()) --after;
  auto before = std::upper_bound(samples.begin(), samples.end(), from_ns,
                                 [](int64_t t, const SchedSample& s) { return t < s.t_ns; });
  if (before != samples.begin()) --before;
  return (*after).*figure - (*before).*figure;
}

// The most any loop thread waited runnable over the window.
int64_t run_delay_over(const StallInputs& in, int64_t from_ns, int64_t to_ns) {
  int64_t most = 0;
  for (const WatchedThread& w : in.loop_threads) most = std::max(most, growth_over(w.samples, from_ns, to_ns));
  return most;
}

// The most a loop thread on `cpu` ran over the window: a loop spinning at
// the canaries' own priority keeps that CPU's canary off it too, and that is
// ours.
int64_t run_time_on(const StallInputs& in, int cpu, int64_t from_ns, int64_t to_ns) {
  int64_t most = 0;
  for (const WatchedThread& w : in.loop_threads) {
    if (cpus_of(w, from_ns, to_ns).count(cpu) == 0) continue;
    most = std::max(most, growth_over(w.samples, from_ns, to_ns, &SchedSample::run_ns));
  }
  return most;
}

void judge(const StallInputs& in, StallEpisode& e) {
  const std::set<int> cpus = loop_cpus(in, e.window_start_ns, e.window_end_ns);
  int64_t gap_from = 0, gap_to = 0;
  for (const CanaryGap& g : in.canary_gaps) {
    if (g.start_ns > e.window_end_ns) break;  // in time order
    if (cpus.count(g.cpu) == 0) continue;
    const int64_t o = overlap(g.start_ns, g.start_ns + g.length_ns, e.window_start_ns, e.window_end_ns);
    if (o > e.canary_gap_ns) {
      e.canary_gap_ns = o;
      e.canary_cpu = g.cpu;
      gap_from = std::max(g.start_ns, e.window_start_ns);
      gap_to = gap_from + o;
    }
  }
  // The canary's CPU was busy with one of our loops all along: not the host.
  if (e.canary_gap_ns > 0 && run_time_on(in, e.canary_cpu, gap_from, gap_to) >= e.canary_gap_ns / 2) e.loop_held_cpu = true;
  e.run_delay_ns = run_delay_over(in, e.window_start_ns, e.window_end_ns);
  e.cpu_pressure_ns = growth_over(in.cpu_pressure, e.window_start_ns, e.window_end_ns);
  const auto needed = static_cast<int64_t>(kExplainsFraction * static_cast<double>(e.stall_ns));
  const int64_t waited = std::max(e.run_delay_ns, e.cpu_pressure_ns);
  if (in.canaries_realtime && e.canary_gap_ns > 0 && e.canary_gap_ns >= needed && !e.loop_held_cpu) e.cause = StallCause::kHost;
  else if (waited > 0 && waited >= needed) e.cause = StallCause::kScheduler;
  else if (e.stall_ns < in.canary_resolution_ns) e.cause = StallCause::kUnattributed;
  else e.cause = StallCause::kProduct;
}

}  // namespace

StallAttribution attribute_stalls(const StallInputs& in) {
  StallAttribution a;
  const int64_t T = in.period_ns;
  int64_t first_trip_ns = INT64_MAX;
  for (const WatchdogTrip& t : in.trips) first_trip_ns = std::min(first_trip_ns, t.trip_ns);
  std::size_t before_trip = 0;
  while (before_trip < in.late_samples.size() && in.late_samples[before_trip].at_ns < first_trip_ns) ++before_trip;
  a.misses_after_trip = in.late_samples.size() - before_trip;
  for (std::size_t i = 0; i < before_trip;) {
    std::size_t j = i;
    while (j + 1 < before_trip && in.late_samples[j + 1].seq == in.late_samples[j].seq + 1) ++j;
    const LateSample &first = in.late_samples[i], &last = in.late_samples[j];
    StallEpisode e;
    e.first_seq = first.seq;
    e.samples = j - i + 1;
    // An unanswered last sample: the loop answered the next one, so it was
    // back by then.
    const int64_t end = last.at_ns + (last.latency_ns >= 0 ? last.latency_ns : 2 * T);
    e.window_start_ns = first.at_ns - T;
    e.window_end_ns = end;
    e.stall_ns = std::max<int64_t>(1, end - (first.at_ns + T));
    judge(in, e);
    a.misses[static_cast<std::size_t>(e.cause)] += e.samples;
    a.episodes.push_back(e);
    i = j + 1;
  }
  for (const WatchdogTrip& t : in.trips) {
    StallEpisode e;
    e.kind = StallEpisode::Kind::kTrip;
    e.window_start_ns = t.last_valid_ns;
    e.window_end_ns = t.trip_ns;
    e.stall_ns = std::max<int64_t>(1, t.trip_ns - t.last_valid_ns);
    judge(in, e);
    ++a.trips[static_cast<std::size_t>(e.cause)];
    a.episodes.push_back(e);
  }
  return a;
}

nlohmann::json stall_attribution_json(const StallInputs& in, const StallAttribution& a) {
  nlohmann::json misses = nlohmann::json::object(), trips = nlohmann::json::object();
  for (StallCause c : kStallCauses) {
    misses[to_string(c)] = a.miss_count(c);
    trips[to_string(c)] = a.trip_count(c);
  }
  nlohmann::json canaries = nlohmann::json::array();
  for (const CanaryCpu& c : in.canary_cpus) {
    canaries.push_back({{"cpu", c.cpu}, {"policy", c.realtime ? "SCHED_FIFO" : "SCHED_OTHER"}, {"priority", c.priority},
                        {"granted", c.realtime && c.pinned}, {"wakes", c.wakes},
                        {"max_gap_us", static_cast<double>(c.max_gap_ns) * 1e-3}, {"gaps_dropped", c.gaps_dropped}});
  }
  nlohmann::json loop_threads = nlohmann::json::array();
  for (const WatchedThread& w : in.loop_threads) {
    const int64_t delay = w.samples.size() < 2 ? 0 : w.samples.back().run_delay_ns - w.samples.front().run_delay_ns;
    loop_threads.push_back({{"role", w.role}, {"pid", w.pid}, {"tid", w.tid}, {"samples", w.samples.size()},
                            {"run_delay_us", static_cast<double>(delay) * 1e-3}});
  }
  nlohmann::json episodes = nlohmann::json::array();
  for (const StallEpisode& e : a.episodes) {
    nlohmann::json j = {{"kind", e.kind == StallEpisode::Kind::kTrip ? "watchdog_trip" : "deadline_misses"},
                        {"cause", to_string(e.cause)},
                        {"at_monotonic_ns", e.window_start_ns},
                        {"stall_us", static_cast<double>(e.stall_ns) * 1e-3},
                        {"canary_gap_us", static_cast<double>(e.canary_gap_ns) * 1e-3},
                        {"canary_cpu", e.canary_cpu},
                        {"run_delay_us", static_cast<double>(e.run_delay_ns) * 1e-3},
                        {"cpu_pressure_us", static_cast<double>(e.cpu_pressure_ns) * 1e-3},
                        {"loop_held_cpu", e.loop_held_cpu}};
    if (e.kind == StallEpisode::Kind::kMisses) {
      j["first_seq"] = e.first_seq;
      j["samples"] = e.samples;
    }
    episodes.push_back(j);
  }
  return {{"misses_by_cause", misses},
          {"misses_after_trip", a.misses_after_trip},
          {"trips_by_cause", trips},
          {"detector",
           {{"canary_resolution_us", static_cast<double>(in.canary_resolution_ns) * 1e-3},
            {"canaries_realtime", in.canaries_realtime},
            {"explains_fraction", kExplainsFraction},
            {"canaries", canaries},
            {"loop_threads", loop_threads},
            {"cpu_pressure_samples", in.cpu_pressure.size()}}},
          {"episodes", episodes},
          {"episodes_listed", episodes.size()},
          {"episodes_total", a.episodes.size()}};
}

}  // namespace hilnet
