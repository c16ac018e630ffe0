// The thesis's multi-run experiments as one command each (in process, fast).
#include "common/config_node.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/study_command.h"
#include "plant_server/plant_session.h"
#include "run/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <fstream>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

std::string study_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hilnet_study_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d.string();
}

TEST(Study, OperatingPoints) {
  const std::string dir = study_dir("op");
  const auto s = run_study(source_dir() + "/deploy/scenarios/bearing_operating_points.yaml", {"mode=inprocess"}, dir);
  const auto& m = s["metrics"];
  EXPECT_EQ(m["points"].size(), 32u);
  ASSERT_FALSE(m["linear_unstable_from_m"].is_null());
  // In process: exactly the grid's 200 um point on every machine (the thesis:
  // about 175 um, the last start it shows recovering).
  EXPECT_DOUBLE_EQ(m["linear_unstable_from_m"].get<double>(), 200e-6);
  EXPECT_TRUE(m["fl_unstable_from_m"].is_null());  // stable until the faces
  for (const auto& p : m["points"]) {
    EXPECT_TRUE(p.contains("start_m") && p.contains("stable") && p.contains("overshoot_pct"));
  }
  EXPECT_TRUE(fs::exists(dir + "/operating_points.png"));
  EXPECT_NE(human_study_summary(s, dir).find("lead-lag unstable from"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/study.csv"));
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(Study, SineMass) {
  const std::string dir = study_dir("mass");
  const auto s = run_study(source_dir() + "/deploy/scenarios/bearing_sine_mass.yaml", {"mode=inprocess"}, dir);
  const auto& c = s["metrics"]["controllers"];
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c["leadlag_3_12"]["kind"], "leadlag");
  EXPECT_EQ(c["feedback_linearization_4_10"]["kind"], "feedback_linearization");
  for (const char* name : {"sliding_mass", "sliding_mass_actuator_inside", "sliding_mass_actuator_outside"}) {
    EXPECT_EQ(c[name]["kind"], "sliding");
    EXPECT_LT(std::abs(c[name]["change_m"]["400"].get<double>()), 2e-6) << name;
    EXPECT_DOUBLE_EQ(c[name]["change_m"]["0"].get<double>(), 0.0);
  }
  EXPECT_GT(c["leadlag_3_12"]["change_pct"]["100"].get<double>(), 3.0);
  EXPECT_NE(human_study_summary(s, dir).find("sliding_mass:"), std::string::npos);
  // The mechanisms that could carry the hardware's larger change: the 270 Hz
  // mode, the amplifier and the probe leave the lead-lag's +100 g change
  // within 0.1 points; the actuator constants 10 % low (the thesis's own
  // uncertainty) raise it by 2 points, towards the hardware's 8 %.
  const double modelled = c["leadlag_3_12"]["change_pct"]["100"].get<double>();
  std::map<std::string, double> change;
  for (const auto& row : s["metrics"]["mechanisms"]) change[row["name"].get<std::string>()] = row["change_pct"]["100"].get<double>();
  ASSERT_EQ(change.size(), 10u);
  for (const char* name : {"mode_270hz", "mode_270hz_zeta_0p005", "mode_270hz_zeta_0p1", "mode_216hz", "amplifier_1p2khz",
                           "probe_rolloff_from_254um"}) {
    EXPECT_NEAR(change[name], modelled, 0.1) << name;
  }
  EXPECT_GT(change["actuator_constants_minus_10pct"], modelled + 1.5);
  EXPECT_LT(change["actuator_constants_plus_10pct"], modelled - 0.5);
  EXPECT_TRUE(fs::exists(dir + "/mechanisms.png"));
  EXPECT_TRUE(fs::exists(dir + "/mechanisms.csv"));
  fs::remove_all(fs::path(dir).parent_path());
}

// The thesis's stepper figures under its open assumptions: the q-hat-3 LQG's
// miss is the friction model (stuck: 170-200 nm in every window; 10 sgn(q4) at
// fixed steps: 3-20 nm, the thesis's order), the classical figure is the window's
// placement (the base's slow swing: the thesis's 7.67 nm lies inside the
// range over the placements under every friction model).
TEST(Study, StepperFidelityShowsWhichAssumptionCarriesEachThesisFigure) {
  const std::string dir = study_dir("fidelity");
  const auto s = run_study(source_dir() + "/deploy/scenarios/stepper_fidelity.yaml", {}, dir);
  const auto& cases = s["metrics"]["cases"];
  ASSERT_EQ(cases.size(), 3u * 4u * 22u);
  std::map<std::string, std::vector<double>> rms;  // controller/friction -> by window, in the file's order
  for (const auto& row : cases) {
    for (const char* key : {"controller", "friction_model", "window", "exposure_rms_m", "window_after_rise_s"}) {
      ASSERT_TRUE(row.contains(key)) << key;
    }
    rms[row["controller"].get<std::string>() + "/" + row["friction_model"].get<std::string>()].push_back(
        row["exposure_rms_m"].get<double>());
  }
  auto after_the_rise = [&](const std::string& key) { return std::vector<double>(rms[key].begin() + 1, rms[key].end()); };
  for (double r : after_the_rise("stepper_lqg_ch8/stick")) EXPECT_GT(r, 150e-9);
  for (const char* f : {"sign", "sign_per_sample", "viscous_sign"}) {
    for (double r : after_the_rise(std::string("stepper_lqg_ch8/") + f)) EXPECT_LT(r, 30e-9) << f;  // a sixth of stuck at most
  }
  for (const char* f : {"stick", "sign", "sign_per_sample", "viscous_sign"}) {
    const auto classical = after_the_rise(std::string("stepper_classical_7_38/") + f);
    EXPECT_LT(*std::min_element(classical.begin(), classical.end()), 7.67e-9) << f;
    EXPECT_GT(*std::max_element(classical.begin(), classical.end()), 7.67e-9) << f;
    for (double r : after_the_rise(std::string("stepper_lqg_y2_integrator/") + f)) EXPECT_LT(r, 10e-9) << f;
  }
  // The shipped placement (100 ms of settling) on the same samples is the
  // shipped classical scenario's first window: the study measures what a run does.
  const auto& row = cases[1];
  ASSERT_EQ(row["window"], "settled_100ms");
  ASSERT_EQ(row["controller"], "stepper_classical_7_38");
  const auto shipped = run_scenario({source_dir() + "/deploy/scenarios/stepper_classical.yaml", {"mode=inprocess"}, dir + "/shipped", true});
  EXPECT_DOUBLE_EQ(row["exposure_rms_per_window_m"][0].get<double>(), shipped["metrics"]["exposure_rms_per_window_m"][0].get<double>());
  EXPECT_DOUBLE_EQ(cases.back()["window_after_rise_s"].get<double>(), 3.1 - 0.5 - 0.5);  // before_next_step
  EXPECT_TRUE(fs::exists(dir + "/fidelity.png"));
  EXPECT_NE(human_study_summary(s, dir).find("combinations of friction model and window"), std::string::npos);
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(Study, SlidingTracksTighterWithLargerLambda) {
  const std::string dir = study_dir("sliding");
  const auto s = run_study(source_dir() + "/deploy/scenarios/bearing_sliding.yaml", {"mode=inprocess"}, dir);
  const auto& r = s["metrics"]["runs"]["sliding_mass"];
  const double e600 = r["600"]["tracking_error_max_m"].get<double>();
  const double e1000 = r["1000"]["tracking_error_max_m"].get<double>();
  EXPECT_LT(e1000, e600);         // lambda is the controller's bandwidth
  EXPECT_LT(e600, 5e-6);          // a few um on the 50 um, 40 Hz sine
  EXPECT_GT(r["600"]["inside_boundary_layer_fraction"].get<double>(), 0.99);  // the layer is attractive
  EXPECT_TRUE(fs::exists(dir + "/runs/sliding_mass_lambda_600/sliding.png"));
  EXPECT_NE(human_study_summary(s, dir).find("lambda 600 rad/s: max |error|"), std::string::npos);
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(Study, BadStudyFileIsNamed) {
  const std::string path = (fs::temp_directory_path() / "hilnet_bad_study.yaml").string();
  std::ofstream(path) << "study: operating_points\nscenario: x\nbase: nope.yaml\ncontrollers: [leadlag_3_12]\nstart_m: [0]\n";
  try {
    run_study(path, {}, study_dir("bad"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hilnet_bad_study.yaml: base: no scenario file"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

TEST(Study, EveryRunIsValidatedBeforeTheFirstStarts) {
  const std::string path = (fs::temp_directory_path() / "hilnet_bad_study2.yaml").string();
  std::ofstream(path) << "study: sine_mass\nscenario: x\nbase: " << source_dir()
                      << "/deploy/scenarios/bearing_step_lockstep.yaml\ncontrollers: [leadlag_3_12, no_such_controller]\n"
                         "added_mass_g: [0]\n";
  const std::string dir = study_dir("bad2");
  EXPECT_THROW(run_study(path, {"mode=inprocess"}, dir), ConfigError);
  EXPECT_FALSE(fs::exists(dir + "/runs/leadlag_3_12_plus_0g"));  // nothing ran
  fs::remove(path);
}

// Thesis ch. 7-8 in lockstep with d = 0 (in process): the shipped stepper
// scenarios and what each controller achieves; docs/results.md explains the
// two that miss the 10 nm spec.
TEST(StepperScenarios, ExposureYAndForcesAtZeroLatency) {
  struct Case {
    const char* scenario;
    const char* controller;
    bool spec;
  };
  for (const Case& c : {Case{"stepper_classical.yaml", "stepper_classical_7_38", false},
                        Case{"stepper_lqg_thesis.yaml", "stepper_lqg_ch8", false},
                        Case{"stepper_lqg.yaml", "stepper_lqg_y2_integrator", true}}) {
    const std::string dir = study_dir(c.controller);
    fs::create_directories(dir);
    const nlohmann::json s = run_scenario({source_dir() + "/deploy/scenarios/" + c.scenario,
                                           {"mode=inprocess", std::string("controller=") + c.controller}, dir, true});
    const auto& m = s["metrics"];
    ASSERT_EQ(m["exposure_rms_per_window_m"].size(), 4u) << c.controller;
    EXPECT_EQ(m["spec_met"].get<bool>(), c.spec) << c.controller << " " << m["exposure_rms_m"];
    EXPECT_LT(m["max_abs_y1_m"].get<double>(), 200e-6) << c.controller;
    EXPECT_FALSE(s["y1_limit_breached"].get<bool>()) << c.controller;
    EXPECT_LT(m["peak_f1_n"].get<double>(), 200.0) << c.controller;
    EXPECT_LT(m["peak_f2_n"].get<double>(), 50.0) << c.controller;
    EXPECT_GT(m["friction_reversals"].get<int>(), 0) << c.controller;
    EXPECT_TRUE(fs::exists(dir + "/y2_error_exposure.png")) << c.controller;
  }
  fs::remove_all(fs::path(study_dir("x")).parent_path());
}

TEST(Study, StepperLatencySweepFindsWhereTheSpecIsLost) {
  const std::string dir = study_dir("latency");
  const auto s = run_study(source_dir() + "/deploy/scenarios/stepper_latency.yaml",
                           {"mode=inprocess"}, dir);
  const auto& c = s["metrics"]["controllers"];
  ASSERT_TRUE(c.contains("stepper_lqg_y2_integrator"));
  const auto& lqg = c["stepper_lqg_y2_integrator"];
  ASSERT_FALSE(lqg["spec_loss_delay_s"].is_null());
  EXPECT_GT(lqg["spec_loss_delay_s"].get<double>(), 0.25e-3);  // holds with a real loop's latency
  EXPECT_LE(lqg["spec_loss_delay_s"].get<double>(), 2e-3);
  EXPECT_EQ(lqg["latency_s"].size(), lqg["exposure_rms_m"].size());
  EXPECT_TRUE(fs::exists(dir + "/latency.png"));
  fs::remove_all(fs::path(dir).parent_path());
}

// A controller that misses samples (a stalled host): the plant holds the last
// force, and the LQG's prediction must hold it too. Six samples in 200 skipped,
// through the moves as well: the fine stage stays well inside its limit.
TEST(StepperScenarios, LqgRidesThroughMissedSamples) {
  const Scenario sc = load_scenario(source_dir() + "/deploy/scenarios/stepper_lqg.yaml",
                                    {"mode=inprocess", "controller=stepper_lqg_y2_integrator", "duration_s=2.4",
                                     "reference.steps=2"});
  const std::unique_ptr<PlantModel> plant = make_plant(sc);
  PlantSession session(*plant, sc.session);
  ControllerCore core(sc.controller(), plant->descriptor("stepper", sc.sample_rate_hz));
  Command c;
  double max_y1 = 0.0;
  for (uint64_t k = 0; k < sc.session.samples; ++k) {
    session.advance_to(static_cast<double>(k) * session.period_s());
    const Measurement& m = session.take_sample(k);
    if (k == 0) core.initialize_bumpless(m);
    if (k % 200 >= 194) continue;  // a 3 ms stall every 100 ms: these never reach the controller
    core.step(m, c);
    session.offer(c, static_cast<double>(k) * session.period_s());
    max_y1 = std::max(max_y1, std::fabs(session.logged(k).truth(0)));
  }
  EXPECT_LT(max_y1, 100e-6) << max_y1;
  EXPECT_EQ(session.counters().watchdog_trips, 0u);
}

// Hu & Kim Figs. 5-7 in lockstep (in process): every axis's error 1 s after
// its step within the paper's figures.
TEST(StageScenarios, ErrorsAfterOneSecondWithinThePapersFigures) {
  const std::map<std::string, double> limit{{"x", 0.15e-6}, {"y", 0.08e-6}, {"phi", 0.2e-6},
                                            {"z", 0.08e-6}, {"theta", 0.3e-6}, {"psi", 0.3e-6}};
  for (const char* scenario : {"stage_horizontal_steps.yaml", "stage_vertical_steps.yaml"}) {
    const std::string dir = study_dir(scenario);
    fs::create_directories(dir);
    const nlohmann::json s = run_scenario({source_dir() + "/deploy/scenarios/" + scenario, {"mode=inprocess"}, dir, true});
    ASSERT_EQ(s["metrics"].size(), 3u) << scenario;
    for (const auto& [axis, m] : s["metrics"].items()) {
      ASSERT_FALSE(m["error_after_1s"].is_null()) << axis;
      EXPECT_LT(m["error_after_1s"].get<double>(), limit.at(axis)) << axis;
      EXPECT_FALSE(m["settling_time_s"].is_null()) << axis;
      EXPECT_LT(m["peak_phase_current_a"].get<double>(), 3.0) << axis;
      EXPECT_EQ(m["cross_axis"].size(), 5u) << axis;
    }
    EXPECT_TRUE(fs::exists(dir + "/stage_axes.png")) << scenario;
  }
  fs::remove_all(fs::path(study_dir("x")).parent_path());
}

}  // namespace
}  // namespace hilnet
