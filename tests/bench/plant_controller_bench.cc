// Cost of the real-time work per sample: the plant's 5 kHz sample (its RK4
// substeps, the sensor chain, a command applied) and the controller's step.
#include "controller_client/controller_core.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"

#include <benchmark/benchmark.h>

namespace hilnet {
namespace {

void run_samples(benchmark::State& state, BearingParams p) {
  p.substeps = static_cast<int>(state.range(0));
  const BearingPlant plant(p);
  SessionSettings s{5000.0, 1, 1e9, 1e9};  // log of one row: the cost is the loop, not the log
  PlantSession session(plant, s);
  ControllerCore core(ControllerSettings{}, plant.descriptor("bearing", 5000.0));
  Command c;
  uint64_t k = 0;
  for (auto _ : state) {
    // One period: integrate to t_k, sample, answer at t_k + 30 us.
    const double t_k = static_cast<double>(k) * session.period_s();
    session.advance_to(t_k);
    const Measurement& m = session.take_sample(k);
    core.step(m, c);
    session.advance_to(t_k + 30e-6);
    session.offer(c, t_k + 30e-6);
    benchmark::DoNotOptimize(m.counts[0]);
    ++k;
  }
  state.counters["substeps"] = static_cast<double>(p.substeps);
}

void BM_BearingSample(benchmark::State& state) { run_samples(state, BearingParams{}); }
BENCHMARK(BM_BearingSample)->Arg(5)->Arg(10)->Arg(20)->Arg(40);

void BM_BearingSampleWithStructuralMode(benchmark::State& state) {
  BearingParams p;
  p.mode.enabled = true;
  run_samples(state, p);
}
BENCHMARK(BM_BearingSampleWithStructuralMode)->Arg(20);

void BM_LeadLagControllerStep(benchmark::State& state) {
  const BearingPlant plant{BearingParams{}};
  ControllerCore core(ControllerSettings{}, plant.descriptor("bearing", 5000.0));
  Measurement m;
  m.count = 1;
  Command c;
  uint64_t k = 0;
  for (auto _ : state) {
    m.seq = k;
    m.t_sample_ns = static_cast<int64_t>(k) * 200000;
    m.counts[0] = static_cast<int32_t>(k & 255);
    core.step(m, c);
    benchmark::DoNotOptimize(c.values[0]);
    ++k;
  }
}
BENCHMARK(BM_LeadLagControllerStep);

}  // namespace
}  // namespace hilnet

BENCHMARK_MAIN();
