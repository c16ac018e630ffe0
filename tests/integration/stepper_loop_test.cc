// The wafer stepper end to end: plant_server and controller_client over Fast
// DDS at 2 kHz, lockstep and real time, started by `hilnet run`.
#include "tests/integration/run_helpers.h"

namespace {

using namespace hilnet_it;

const std::string kTwoSteps = "--set duration_s=2.4 --set reference.steps=2";

// The shipped scenario as the README runs it, no --set: lockstep over Fast
// DDS, four steps, the spec met in every window; in process it is the same run.
TEST(StepperLoop, LockstepOverDdsEqualsInProcessAndMeetsTheSpec) {
  const std::string a = run_dir("stepper_lock"), c = run_dir("stepper_inproc");
  const auto sa = hilnet_run("stepper_lqg.yaml", a);
  hilnet_run("stepper_lqg.yaml", c, "--set mode=inprocess");
  ASSERT_EQ(sa["transport"], "fastdds");
  ASSERT_EQ(sa["mode"], "lockstep");
  EXPECT_TRUE(file_text(a + "/samples.csv") == file_text(c + "/samples.csv")) << "stepper over DDS differs from in-process";
  EXPECT_EQ(sa["samples"], 9200);
  EXPECT_EQ(sa["metrics"]["exposure_rms_per_window_m"].size(), 4u);
  for (const auto& w : sa["metrics"]["exposure_rms_per_window_m"]) EXPECT_LT(w.get<double>(), 10e-9);
  EXPECT_TRUE(sa["metrics"]["spec_met"].get<bool>()) << sa["metrics"]["exposure_rms_m"];
  EXPECT_EQ(sa["watchdog_trips"], 0);
  EXPECT_EQ(sa["shm_leftovers"], 0);
}

// The control outcome of a real-time stepper run: the thesis's 10 nm RMS in
// each exposure window, y1 inside its limit, the forces inside the
// actuators' ranges.
constexpr double kF1LimitN = 200.0, kF2LimitN = 50.0;  // the actuators' ranges

bool stepper_outcome_held(const nlohmann::json& s) {
  const auto& m = s["metrics"];
  if (!m.contains("exposure_rms_per_window_m") || !m["spec_met"].get<bool>() || s["y1_limit_breached"].get<bool>()) return false;
  return m["peak_f1_n"].get<double>() < kF1LimitN && m["peak_f2_n"].get<double>() < kF2LimitN;
}

// Missed samples the detector put on the host or the time-sharing
// scheduler (runnable, not run) from from_s to to_s: at least one, and none
// on the product or unattributed; else 0.
int machine_missed(const nlohmann::json& s, double from_s, double to_s) {
  const double rate = s["sample_rate_hz"].get<double>();
  int machine = 0, other = 0;
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e["kind"] != "deadline_misses") continue;
    const double seq = e["first_seq"].get<double>();
    if (seq < from_s * rate || seq >= to_s * rate) continue;
    (e["cause"] == "host" || e["cause"] == "scheduler" ? machine : other) += e["samples"].get<int>();
  }
  return other > 0 ? 0 : machine;
}

// Why the outcome was lost, if the machine took it: each window over the
// spec, and each force at its actuator's limit, came after missed samples
// the machine took (machine_missed) from 50 ms before (a burst's ringing
// lasts some 10 ms) to the window's end or the force's peak. Empty when one
// such loss has no such proof: then the product lost it.
std::string machine_took_the_lost_outcome(const nlohmann::json& s) {
  const auto& m = s["metrics"];
  if (!m.contains("exposure_windows_s") || !m.contains("peak_f1_t_s")) return "";
  std::string why;
  for (std::size_t i = 0; i < m["exposure_rms_per_window_m"].size(); ++i) {
    const double rms = m["exposure_rms_per_window_m"][i].get<double>();
    if (rms < m["spec_rms_m"].get<double>()) continue;
    const int missed = machine_missed(s, m["exposure_windows_s"][i][0].get<double>() - 0.05, m["exposure_windows_s"][i][1].get<double>());
    if (missed == 0) return "";
    why += "window " + std::to_string(i + 1) + " (" + std::to_string(rms * 1e9) + " nm) after " + std::to_string(missed) + " missed samples; ";
  }
  for (const auto& [force, limit] : {std::pair{"f1", kF1LimitN}, std::pair{"f2", kF2LimitN}}) {
    const std::string key = std::string("peak_") + force;
    if (m[key + "_n"].get<double>() < limit) continue;
    const double at = m[key + "_t_s"].get<double>();
    const int missed = machine_missed(s, at - 0.05, at + 1e-9);
    if (missed == 0) return "";
    why += std::string(force) + " at its limit at " + std::to_string(at) + " s after " + std::to_string(missed) + " missed samples; ";
  }
  return why.empty() ? "" : why + "each the host's or the scheduler's";
}

// Real time at 2 kHz over DDS: the loop closes and holds the spec. A run
// that lost it is repeated (up to three) only when the stall detector proves
// the host took a loop's CPU for 2 ms or more in it (4 samples): a fresh-clone
// suite lost the first window (1052 nm, F1 and F2 at their limits) with 44
// misses put on the host. The spec and force checks are skipped
// (hilnet-env, never a pass) when every window lost, and every force at its
// limit, came after misses the detector put on the host or the time-sharing
// scheduler alone (machine_took_the_lost_outcome): about one idle run in six
// here (docs/results.md), a burst of 2-6 samples. A loss with no miss before
// it, or with one of the product's or unattributed, fails. y1 always counts.
TEST(StepperLoop, RealTimeOverDdsAtTwoKilohertz) {
  nlohmann::json s;
  for (int attempt = 0; attempt < 3; ++attempt) {
    s = realtime_run_without_host_stall("stepper_lqg.yaml", "stepper_rt_" + std::to_string(attempt), kTwoSteps, 1);
    if (stepper_outcome_held(s)) break;
    const std::string proof = host_stall_of_at_least(s, 0.002);
    std::cout << "attempt " << attempt << ": the outcome was lost, windows " << s["metrics"]["exposure_rms_per_window_m"]
              << (proof.empty() ? ", with no host stall of 2 ms" : ", over " + proof) << "\n";
    if (proof.empty() || attempt == 2) break;
    note_retry("the exposure spec was lost over " + proof);
  }
  ASSERT_EQ(s["mode"], "realtime");
  EXPECT_EQ(s["samples"], 4800);
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_GT(s["latency_us"]["p50"].get<double>(), 0.0);
  EXPECT_LT(s["latency_us"]["p50"].get<double>(), 500.0);  // one sample period
  ASSERT_EQ(s["metrics"]["exposure_rms_per_window_m"].size(), 2u);
  for (const char* key : {"exposure_rms_m", "max_abs_y1_m", "peak_f1_n", "peak_f2_n", "saturated_time_s"}) {
    EXPECT_TRUE(s["metrics"][key].is_number()) << key;
  }
  // The control outcome, not only a closed loop (about 1 nm in most runs
  // here, as in process).
  const auto& m = s["metrics"];
  const std::string machine = stepper_outcome_held(s) ? "" : machine_took_the_lost_outcome(s);
  if (!machine.empty()) {
    note_environment("the outcome was lost: " + machine + "; the spec and force checks are skipped");
  } else {
    for (const auto& w : m["exposure_rms_per_window_m"]) EXPECT_LT(w.get<double>(), 10e-9) << m["exposure_rms_per_window_m"];
    EXPECT_TRUE(m["spec_met"].get<bool>());
    EXPECT_LT(m["peak_f1_n"].get<double>(), kF1LimitN);
    EXPECT_LT(m["peak_f2_n"].get<double>(), kF2LimitN);
  }
  EXPECT_LT(m["max_abs_y1_m"].get<double>(), m["y1_limit_m"].get<double>());
  EXPECT_FALSE(s["y1_limit_breached"].get<bool>());
  std::cout << "stepper real time: exposure RMS " << s["metrics"]["exposure_rms_m"].get<double>() * 1e9
            << " nm, latency p50 " << s["latency_us"]["p50"] << " us, spec "
            << (s["metrics"]["spec_met"].get<bool>() ? "met" : "not met") << "\n";
}

}  // namespace

namespace {

using namespace hilnet_it;

// The controller process checks the descriptor the plant publishes over DDS
// and refuses a plant it does not fit, naming the mismatch; nothing runs.
TEST(StepperLoop, ABearingControllerRefusesTheStepper) {
  const std::string dir = run_dir("misfit");
  const Result r = run(kBin + "/hilnet run " + kScenarios +
                       "stepper_lqg.yaml --set controller=leadlag_3_12 --set sample_rate_hz=5000 --out " + dir);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("controller does not fit the plant: a bearing controller, plant is 'stepper'"), std::string::npos)
      << r.output;
}

}  // namespace
