// The real-time path never allocates. Every heap allocation reaches malloc
// (operator new through libstdc++, Eigen's dynamic matrices directly), so the
// test counts at malloc itself: glibc lets a program define malloc and its
// kin, and __libc_malloc and friends are the allocator underneath. A positive
// control shows that both kinds are counted.
#include "controller_client/controller_core.h"
#include "controller_client/estimators.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"
#include "plant_server/stage_plant.h"
#include "plant_server/stepper_plant.h"
#include "run/inprocess_run.h"
#include "run/scenario.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
}

namespace hilnet {
namespace {

// The session's whole run in lockstep, the controller answering in process
// after latency_s: the allocations counted while it runs.
long allocations_in_closed_loop(PlantSession& session, ControllerCore& core, double latency_s) {
  InProcessPeer peer(core);
  LockstepSettings settings;
  settings.latency_s = latency_s;
  const std::atomic<bool> stop{false};
  const long before = g_allocations.load();
  run_lockstep(session, peer, settings, LinkSettings{}, stop);
  return g_allocations.load() - before;
}

// The positive control: what the counter must see.
TEST(NoAllocationControl, OperatorNewAndEigenMatricesAreCounted) {
  long before = g_allocations.load();
  std::vector<double> v(16);
  EXPECT_GE(g_allocations.load() - before, 1) << "operator new was not counted";
  before = g_allocations.load();
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(8, 8);
  EXPECT_GE(g_allocations.load() - before, 1) << "an Eigen dynamic matrix was not counted";
  EXPECT_EQ(m(3, 3) + v[0], 1.0);
}

class NoAllocation : public ::testing::TestWithParam<const char*> {};

TEST_P(NoAllocation, PlantAndControllerSteps) {
  const BearingPlant plant{BearingParams{}};
  PlantSession session(plant, SessionSettings{5000.0, 2000, 0.02, 0.5});
  ControllerSettings cs;
  cs.type = GetParam();
  if (cs.type == "feedback_linearization") cs.bearing.lead_lag.gain = 75.0;
  cs.reference.kind = ReferenceSettings::Kind::kSine;
  ControllerCore core(cs, plant.descriptor("bearing", 5000.0));
  EXPECT_EQ(allocations_in_closed_loop(session, core, 30e-6), 0);
  EXPECT_EQ(session.counters().rejected_commands, 0u);
  EXPECT_FALSE(session.safe());
}

// The stepper's laws, on the stepper plant (friction events included).
TEST(NoAllocationStepper, MimoLeadLagAndLqgSteps) {
  const StepperPlant plant{StepperParams{}};
  for (const char* file : {"stepper_classical_7_38", "stepper_lqg_y2_integrator"}) {
    const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stepper_lqg.yaml",
                                      {"mode=inprocess", std::string("controller=") + file});
    PlantSession session(plant, SessionSettings{2000.0, 2000, 0.02, 0.5});
    ControllerCore core(sc.controller(), plant.descriptor("stepper", 2000.0));
    EXPECT_EQ(allocations_in_closed_loop(session, core, 0.0), 0) << file;
    EXPECT_EQ(session.counters().rejected_commands, 0u) << file;
  }
}

TEST(NoAllocationStage, NinePhaseCurrentsStep) {
  const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stage_vertical_steps.yaml", {"mode=inprocess"});
  const StagePlant plant{sc.stage};
  PlantSession session(plant, SessionSettings{5000.0, 2000, 0.02, 0.5});
  ControllerCore core(sc.controller(), plant.descriptor("stage", 5000.0));
  EXPECT_EQ(allocations_in_closed_loop(session, core, 30e-6), 0);
  EXPECT_EQ(session.counters().rejected_commands, 0u);
}

TEST(NoAllocationEstimator, CurrentEstimatorStep) {
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(9, 9) * 0.9, Gamma = Eigen::MatrixXd::Ones(9, 3);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(3, 9), Ke = Eigen::MatrixXd::Ones(9, 3) * 0.01;
  C.leftCols(3).setIdentity();
  design::CurrentEstimator e(Phi, Gamma, C, Ke);
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(3), y = Eigen::VectorXd::Ones(3);
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) e.step(u, y);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(EveryController, NoAllocation, ::testing::Values("lead_lag", "feedback_linearization", "sliding"));

}  // namespace
}  // namespace hilnet
