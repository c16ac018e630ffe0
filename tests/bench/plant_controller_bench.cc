// Cost of the real-time work per sample: the plant's 5 kHz sample (its RK4
// substeps, the sensor chain, a command applied) and the controller's step.
#include "controller_client/controller_core.h"
#include "controller_client/lqr.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"
#include "plant_server/stage_plant.h"
#include "plant_server/stepper_plant.h"
#include "run/scenario.h"

#include <benchmark/benchmark.h>

namespace hilnet {
namespace {

// One period of the closed loop: integrate to t_k, sample, answer at t_k + latency_s.
void sample_and_answer(PlantSession& session, ControllerCore& core, Command& c, uint64_t k, double latency_s) {
  const double t_k = static_cast<double>(k) * session.period_s();
  session.advance_to(t_k);
  const Measurement& m = session.take_sample(k);
  if (k == 0) core.initialize_bumpless(m);
  core.step(m, c);
  session.advance_to(t_k + latency_s);
  session.offer(c, t_k + latency_s);
  benchmark::DoNotOptimize(c.values[0]);
}

void run_samples(benchmark::State& state, BearingParams p) {
  p.substeps = static_cast<int>(state.range(0));
  const BearingPlant plant(p);
  SessionSettings s{5000.0, 1, 1e9, 1e9};  // log of one row: the cost is the loop, not the log
  PlantSession session(plant, s);
  ControllerCore core(ControllerSettings{}, plant.descriptor("bearing", 5000.0));
  Command c;
  uint64_t k = 0;
  for (auto _ : state) sample_and_answer(session, core, c, k++, 30e-6);
  state.counters["substeps"] = static_cast<double>(p.substeps);
}

// The shipped integrator (the amplifier's current and force transient in closed
// form, RK4 for the rest) at its default 4 substeps and around it.
void BM_BearingSample(benchmark::State& state) { run_samples(state, BearingParams{}); }
BENCHMARK(BM_BearingSample)->Arg(2)->Arg(4)->Arg(8);

// Plain RK4 through every state, at the 20 substeps the amplifier needed before.
void BM_BearingSampleRk4(benchmark::State& state) {
  BearingParams p;
  p.integrator = BearingParams::Integrator::kRk4;
  run_samples(state, p);
}
BENCHMARK(BM_BearingSampleRk4)->Arg(20);

void BM_BearingSampleWithStructuralMode(benchmark::State& state) {
  BearingParams p;
  p.mode.enabled = true;
  run_samples(state, p);
}
BENCHMARK(BM_BearingSampleWithStructuralMode)->Arg(4);

void controller_steps(benchmark::State& state, const ControllerSettings& settings) {
  const BearingPlant plant{BearingParams{}};
  ControllerCore core(settings, plant.descriptor("bearing", 5000.0));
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
void BM_LeadLagControllerStep(benchmark::State& state) { controller_steps(state, ControllerSettings{}); }
BENCHMARK(BM_LeadLagControllerStep);

// A Python law (examples/python_controller/lead_pi.py, (3.12) in SI units)
// through the embedded interpreter: numpy arrays in, a command array back.
void BM_PythonLeadPiStep(benchmark::State& state) {
  const Scenario s = load_scenario(std::string(HILNET_SOURCE_DIR) + "/examples/python_controller/bearing_step.yaml", {});
  controller_steps(state, s.controller());
}
BENCHMARK(BM_PythonLeadPiStep);

void BM_FeedbackLinearizationStep(benchmark::State& state) {
  ControllerSettings s;
  s.type = "feedback_linearization";
  s.bearing.lead_lag.gain = 75.0;
  s.bearing.lead_lag.output_limit = 100.0;
  controller_steps(state, s);
}
BENCHMARK(BM_FeedbackLinearizationStep);

void BM_SlidingStep(benchmark::State& state) {
  ControllerSettings s;
  s.type = "sliding";
  s.reference.kind = ReferenceSettings::Kind::kSine;
  controller_steps(state, s);
}
BENCHMARK(BM_SlidingStep);

// The stepper at 2 kHz: its 10 RK4 substeps with friction-event location,
// both sensors, and each controller's step, from the shipped controller files.
void stepper_samples(benchmark::State& state, const char* controller) {
  const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stepper_lqg.yaml",
                                    {"mode=inprocess", std::string("controller=") + controller});
  const StepperPlant plant(sc.stepper);
  PlantSession session(plant, SessionSettings{2000.0, 1, 1e9, 1e9});
  ControllerCore core(sc.controller(), plant.descriptor("stepper", 2000.0));
  Command c;
  uint64_t k = 0;
  for (auto _ : state) sample_and_answer(session, core, c, k++, 0.0);
}
void BM_StepperSampleClassical(benchmark::State& state) { stepper_samples(state, "stepper_classical_7_38"); }
BENCHMARK(BM_StepperSampleClassical);
void BM_StepperSampleLqg(benchmark::State& state) { stepper_samples(state, "stepper_lqg_y2_integrator"); }
BENCHMARK(BM_StepperSampleLqg);

// The maglev stage at 5 kHz: 4 RK4 substeps through the force law (1) of three
// motors, nine sensors, and the controller's step (both modes, commutation).
void BM_StageSample(benchmark::State& state) {
  const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stage_horizontal_steps.yaml", {"mode=inprocess"});
  const StagePlant plant(sc.stage);
  PlantSession session(plant, SessionSettings{5000.0, 1, 1e9, 1e9});
  ControllerCore core(sc.controller(), plant.descriptor("stage", 5000.0));
  Command c;
  uint64_t k = 0;
  for (auto _ : state) sample_and_answer(session, core, c, k++, 0.0);
}
BENCHMARK(BM_StageSample);

// The stepper LQG's whole design at configure time: ZOH, 9-state DARE with Q
// spanning 1e12 to 1e20, and the Kalman gain.
void BM_StepperLqgDesign(benchmark::State& state) {
  const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stepper_lqg_thesis.yaml", {"mode=inprocess"});
  for (auto _ : state) {
    const LqgDesign d = design_lqg(sc.controller().lqg, 2000.0);
    benchmark::DoNotOptimize(d.K(0, 0));
  }
}
BENCHMARK(BM_StepperLqgDesign)->Unit(benchmark::kMicrosecond);

// The maglev stage's 9-state horizontal design (SPEC.md §3), Q spanning ten decades.
void BM_Lqr9StateMaglevHorizontal(benchmark::State& state) {
  const double kf = 20.15, m = 5.91, izz = 0.054, l1y = 49.745e-3, l2y = 52.719e-3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6), B = Eigen::MatrixXd::Zero(6, 3), C = Eigen::MatrixXd::Zero(3, 6);
  A.topRightCorner(3, 3).setIdentity();
  B(3, 2) = kf / m;
  B(4, 0) = B(4, 1) = kf / m;
  B(5, 0) = -kf * l1y / izz;
  B(5, 1) = kf * l2y / izz;
  C.leftCols(3).setIdentity();
  const design::Augmented aug = design::augment_integrators(A, B, C, false);
  Eigen::VectorXd q(9);
  q << 1e4, 1e4, 1e5, 1, 1, 1, 1e8, 1e8, 1e10;
  const Eigen::MatrixXd Q = q.asDiagonal();
  for (auto _ : state) {
    const auto r = design::lqr(aug.A, aug.B, Q, Eigen::MatrixXd::Identity(3, 3));
    benchmark::DoNotOptimize(r.K(0, 0));
  }
}
BENCHMARK(BM_Lqr9StateMaglevHorizontal)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hilnet

BENCHMARK_MAIN();
