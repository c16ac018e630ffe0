// The loop transmission measured as the thesis measured it (Fig. 3-6): a
// stepped sine at the bearing's summing junction, the loop closed over Fast
// DDS by plant_server and controller_client, `hilnet bode`, `hilnet sweep` and
// `hilnet margin` on top. The model is the ZOH + delay discretisation of the
// linearised plant with the RC filter and the controller (bearing_loop_model).
#include "tests/integration/run_helpers.h"

#include <cmath>
#include <complex>

namespace {

using namespace hilnet_it;

// The thesis's own loop, from its printed numbers alone (not from hilnet's
// model): the plant (3.5) 23.913/(s^2 - 17080.745) m/A under ZOH at 5 kHz
// ((3.8)), the controller (3.12), the amplifier's 0.127 A/V and the probe
// into the A/D at 1.9685e4 V/m (SPEC.md §1). Crossover and phase margin.
struct Margins {
  double crossover_hz = 0, phase_margin_deg = 0;
};
Margins printed_312_on_35() {
  using C = std::complex<double>;
  const double T = 1.0 / 5000.0, K = 23.913, a = std::sqrt(17080.745);
  auto loop = [&](double f_hz) {
    const C z = std::exp(C(0, 2 * M_PI * f_hz * T));
    // ZOH of K/(s^2 - a^2): (1 - 1/z) Z{K / (s (s - a)(s + a))}, by partial fractions.
    const C plant = (1.0 - 1.0 / z) * (-K / (a * a) * z / (z - 1.0) + K / (2 * a * a) * z / (z - std::exp(a * T)) +
                                       K / (2 * a * a) * z / (z - std::exp(-a * T)));
    const C controller = 25.0 * (z - 0.9601) / (z - 1.0) * (z - 0.965508) / (z - 0.481909);
    return controller * 0.127 * plant * 1.9685e4;
  };
  Margins m;
  for (double f = 10.0; f < 1000.0; f += 0.01) {
    if (std::abs(loop(f)) >= 1.0 && std::abs(loop(f + 0.01)) < 1.0) m.crossover_hz = f;
  }
  m.phase_margin_deg = 180.0 + std::arg(loop(m.crossover_hz)) * 180.0 / M_PI;
  return m;
}

TEST(LoopTransmission, LockstepOverDdsMatchesTheModelFrom10To300Hz) {
  const std::string dir = run_dir("bode_lockstep");
  const auto s = hilnet_run("bearing_bode.yaml", dir);
  ASSERT_EQ(s["transport"], "fastdds");
  ASSERT_EQ(s["mode"], "lockstep");
  EXPECT_FALSE(s["contact"].get<bool>());
  const auto& m = s["metrics"];
  // Lockstep: the same figures on every machine (the samples are pinned in
  // tests/golden/samples_sha256.txt); within 10 %.
  EXPECT_NEAR(m["max_model_error_db"].get<double>(), 0.1204, 0.1 * 0.1204);
  EXPECT_NEAR(m["max_model_error_deg"].get<double>(), 0.6745, 0.1 * 0.6745);
  // The CLI on the same run directory writes the JSON the issue names.
  const Result r = run(kBin + "/hilnet bode " + dir + " --out " + dir + "/bode_cli.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const auto b = read_json(dir + "/bode_cli.json");
  ASSERT_EQ(b["points"].size(), 25u);
  EXPECT_NEAR(b["points"].front()["f_hz"].get<double>(), 10.0, 0.1);
  EXPECT_NEAR(b["points"].back()["f_hz"].get<double>(), 300.0, 3.0);
  ASSERT_EQ(b["plant_points"].size(), 25u);
  for (const char* k : {"crossover_hz", "phase_margin_deg", "delay_margin_s"}) EXPECT_TRUE(b[k].is_number()) << k;
  EXPECT_TRUE(b.contains("gain_margin_db"));
  EXPECT_NEAR(b["crossover_hz"].get<double>(), b["model"]["crossover_hz"].get<double>(),
              0.05 * b["model"]["crossover_hz"].get<double>());
  EXPECT_NEAR(b["phase_margin_deg"].get<double>(), b["model"]["phase_margin_deg"].get<double>(), 2.0);
  EXPECT_TRUE(fs::exists(dir + "/bode.png"));
  // Against the thesis's printed loop (92.0 Hz, 41.0 deg here), not only hilnet's
  // own model: the emulator adds what the thesis's hardware has and (3.5)
  // leaves out, the 670 Hz anti-alias filter and the 30 us ISR, and takes
  // exactly their phase at the crossover (7.8 + 1.0 deg) and no more.
  const Margins thesis = printed_312_on_35();
  const double fc = b["crossover_hz"].get<double>();
  const double rc_and_isr_deg = std::atan(fc / 670.0) * 180.0 / M_PI + 360.0 * fc * 30e-6;
  std::cout << "printed (3.5) with (3.12): " << thesis.crossover_hz << " Hz, " << thesis.phase_margin_deg << " deg; measured "
            << fc << " Hz, " << b["phase_margin_deg"].get<double>() << " deg (RC filter and ISR: " << rc_and_isr_deg << " deg)\n";
  EXPECT_NEAR(fc, thesis.crossover_hz, 0.02 * thesis.crossover_hz);
  EXPECT_NEAR(b["phase_margin_deg"].get<double>(), thesis.phase_margin_deg - rc_and_isr_deg, 2.0);
}

// PM(tau) = PM(0) - 360 f_c tau: an added delay takes phase and leaves the magnitude alone.
TEST(LoopTransmission, PhaseMarginFallsBy360FcTauWithAddedDelay) {
  const std::string dir = run_dir("bode_sweep");
  const Result r = run(kBin + "/hilnet sweep " + kScenarios + "bearing_bode.yaml --set mode=inprocess " +
                       "--param link.delay_us=0:100:400 --plot metrics.phase_margin_deg --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream csv(dir + "/sweep.csv");
  std::string header;
  std::getline(csv, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  auto col = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    EXPECT_NE(it, names.end()) << n;
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t tau_col = col("link.delay_us"), pm_col = col("metrics.phase_margin_deg"), fc_col = col("metrics.crossover_hz");
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(csv, line);) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    rows.push_back({std::stod(cells[tau_col]), std::stod(cells[pm_col]), std::stod(cells[fc_col])});
  }
  ASSERT_EQ(rows.size(), 5u);
  const double pm0 = rows[0][1], fc = rows[0][2];
  for (const auto& row : rows) {
    const double predicted = pm0 - 360.0 * fc * row[0] * 1e-6;
    std::cout << "tau " << row[0] << " us: PM " << row[1] << " deg, predicted " << predicted << "\n";
    EXPECT_NEAR(row[1], predicted, 2.0) << "tau " << row[0] << " us";
  }
  EXPECT_LT(rows.back()[1], pm0 - 10.0);  // the delay really was applied
  EXPECT_TRUE(fs::exists(dir + "/sweep_metrics_phase_margin_deg.png"));
}

TEST(LoopTransmission, MarginOnAddedDelayAgreesWithTheModelsDelayMargin) {
  const std::string dir = run_dir("margin");
  const Result r = run(kBin + "/hilnet margin " + kScenarios + "bearing_step_lockstep.yaml --set mode=inprocess " +
                       "--param link.delay_us --out " + dir + "/margin.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const auto m = read_json(dir + "/margin.json");
  ASSERT_TRUE(m.contains("model_critical_value"));
  EXPECT_EQ(m["param"], "link.delay_us");
  EXPECT_LT(std::fabs(m["model_relative_error"].get<double>()), 0.10);
  EXPECT_LT(m["tolerance"].get<double>(), 0.01 * m["critical_value"].get<double>());
  // The bisection saw both sides.
  bool stable = false, unstable = false;
  for (const auto& run : m["runs"]) (run["stable"].get<bool>() ? stable : unstable) = true;
  EXPECT_TRUE(stable && unstable);
}

}  // namespace

namespace {

using namespace hilnet_it;

// In real time the model's delay is zero (nothing is configured): the phase
// the measured loop has beyond it is the transport's, and to first order it
// is the mean loop latency the plant measured (latency = t_applied - t_k).
const std::string kShortSweep =
    "--set duration_s=2.4 --set injection.points=12 --set injection.from_hz=30 --set injection.settle_cycles=3 "
    "--set injection.measure_cycles=8 --set injection.amplitude_v=0.02";

TEST(LoopTransmission, RealTimeExtraPhaseMatchesTheMeasuredMeanLatency) {
  // A host stall of several milliseconds lets the unstable plant fall onto a
  // pole face (seen here: plant wake lags of 4-28 ms); bode leaves out the
  // frequencies measured from then on. An attempt counts with 6 of 12 left;
  // another is made only when the stall detector proves the host's: a trip
  // of the host's, or a host stall of 4 ms or more in the 100 ms before the
  // contact.
  nlohmann::json s;
  for (int attempt = 0; attempt < 3; ++attempt) {
    // 12 frequencies from 30 Hz, 3 + 8 cycles each: 2.1 s of sweep, so a host
    // stall is less likely to land in it; the extra phase is plain above 30 Hz.
    s = hilnet_run("bearing_bode.yaml", run_dir("bode_rt" + std::to_string(attempt)), kShortSweep + " --set mode=realtime");
    const std::size_t excluded = s["metrics"].value("excluded_frequencies", 12);
    if (excluded <= 6) break;
    std::string proof = host_stall_proof(s);
    if (proof.empty()) proof = host_stall_before(s, s.value("first_contact_monotonic_ns", int64_t{-1}), 0.004);
    std::cout << "attempt " << attempt << ": " << excluded << " frequencies excluded, contact at " << s["first_contact_s"]
              << " s, plant wake lag up to " << s.value("plant_max_wake_lag_us", 0.0) << " us; "
              << (proof.empty() ? "no host stall proven: the run stands" : proof) << "\n";
    if (proof.empty() || attempt == 2) break;
    note_retry(std::to_string(excluded) + " frequencies excluded after " + proof);
  }
  ASSERT_EQ(s["mode"], "realtime");
  ASSERT_LE(s["metrics"].value("excluded_frequencies", 12), 6);
  const double fitted_us = s["metrics"]["fitted_extra_delay_s"].get<double>() * 1e6;
  const double mean_us = s["latency_us"]["mean"].get<double>();
  std::cout << "real time: extra delay fitted to the phase " << fitted_us << " us, mean loop latency " << mean_us
            << " us (p50 " << s["latency_us"]["p50"] << ", p99 " << s["latency_us"]["p99"] << ")\n";
  EXPECT_GT(fitted_us, 20.0);  // the transport's lag is really there
  EXPECT_NEAR(fitted_us, mean_us, 0.25 * mean_us);
}

}  // namespace

namespace {

using namespace hilnet_it;

// The emulated link in real time: the plant holds measurements and commands
// back in its delay lines, on top of what Fast DDS takes.
TEST(LinkEmulation, RealTimeDelaysAddToTheTransportsLatency) {
  const auto plain = realtime_run_without_host_stall("bearing_step.yaml", "link_rt_plain", "--set duration_s=1.0");
  const auto delayed = realtime_run_without_host_stall(
      "bearing_step.yaml", "link_rt_delayed", "--set duration_s=1.0 --set link.delay_us=250 --set link.measurement.delay_us=100");
  ASSERT_EQ(delayed["mode"], "realtime");
  const double p50_plain = plain["latency_us"]["p50"].get<double>(), p50_delayed = delayed["latency_us"]["p50"].get<double>();
  std::cout << "real time: latency p50 " << p50_plain << " us plain, " << p50_delayed << " us with 100 + 250 us added\n";
  EXPECT_NEAR(p50_delayed - p50_plain, 350.0, 60.0);
  EXPECT_GE(delayed["latency_us"]["p50"].get<double>(), 350.0);
  EXPECT_EQ(delayed["link"]["command"]["delay_us"], 250.0);
}

}  // namespace
