// Users' own controllers (docs/extending.md), end to end: a C++ plugin built
// against an installed hilnet, a Python law, a live swap to it, and the
// one-line errors of a plugin or module that cannot run.
#include "run_helpers.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

using namespace hilnet_it;
namespace fs = std::filesystem;

const std::string kSource = HILNET_SOURCE_DIR;
const std::string kBuild = fs::path(kBin).parent_path().string();
// Scenario paths as hilnet_run takes them: relative to deploy/scenarios/.
const std::string kPluginExample = "../../examples/custom_controller/";
const std::string kPythonExample = "../../examples/python_controller/";
const std::string kPlantExample = "../../examples/custom_plant/";

std::string one_line(const Result& r) {
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  return r.output;
}

void write_file(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

// The units of deploy/systemd/ with their /usr/local paths moved to `prefix`.
int verify_units(const std::string& prefix, const std::string& dir) {
  int worst = 0;
  for (const std::string unit : {"hilnet-plant@", "hilnet-controller@"}) {
    const std::string copy = dir + "/" + unit + ".service";
    ::mkdir(dir.c_str(), 0755);
    run("sed 's|/usr/local|" + prefix + "|' " + kSource + "/deploy/systemd/" + unit + ".service > " + copy);
    const Result r = run("systemd-analyze verify --man=no " + dir + "/" + unit + "bearing.service");
    std::cout << unit << ": " << r.output;
    worst = std::max(worst, r.exit_code);
  }
  return worst;
}

// The largest |a - b| of the column over t in [from_s, to_s).
double max_difference(const std::string& a_csv, const std::string& b_csv, const std::string& column, double from_s, double to_s) {
  std::ifstream a(a_csv), b(b_csv);
  std::string la, lb;
  std::getline(a, la);
  std::getline(b, lb);
  std::vector<std::string> names;
  std::stringstream header(la);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  const auto col = static_cast<std::size_t>(std::find(names.begin(), names.end(), column) - names.begin());
  EXPECT_LT(col, names.size()) << column;
  double worst = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    auto fields = [](const std::string& line) {
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
      return v;
    };
    const auto x = fields(la), y = fields(lb);
    if (x[0] >= from_s && x[0] < to_s) worst = std::max(worst, std::fabs(x[col] - y[col]));
  }
  return worst;
}

// ./hilnet install, then the example plugin's own CMake project against it,
// then the real-time loop over Fast DDS with it; the systemd units find the
// installed processes. Then the plugin as the target of a live swap and a
// live tuning, and its parameter errors.
TEST(Extending, APluginBuiltAgainstTheInstalledHilnetClosesTheRealTimeLoop) {
  const std::string dir = run_dir("plugin");
  const std::string prefix = dir + "/prefix", build = dir + "/build";
  fs::create_directories(dir);
  EXPECT_NE(verify_units(prefix, dir + "/units_before"), 0);  // nothing installed there yet
  const Result install = run("HILNET_BUILD_DIR=" + kBuild + " bash " + kSource + "/hilnet install --prefix " + prefix);
  ASSERT_EQ(install.exit_code, 0) << install.output;
  EXPECT_EQ(verify_units(prefix, dir + "/units_after"), 0);
  const Result configure = run("cmake -S " + kSource + "/examples/custom_controller -B " + build + " -DCMAKE_PREFIX_PATH=" + prefix);
  ASSERT_EQ(configure.exit_code, 0) << configure.output;
  const Result compile = run("cmake --build " + build);
  ASSERT_EQ(compile.exit_code, 0) << compile.output;
  const std::string library = " --set controller_params.library=" + build + "/libbearing_pid.so";

  const auto s = realtime_run_without_host_stall(kPluginExample + "bearing_step.yaml", "plugin_rt", library);
  EXPECT_EQ(s["controller"], "bearing_pid");
  EXPECT_EQ(s["controller_law"]["type"], "plugin");
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  ASSERT_FALSE(s["metrics"]["settling_time_s"].is_null());
  EXPECT_LT(s["metrics"]["settling_time_s"].get<double>(), 0.05);
  EXPECT_LT(std::fabs(s["metrics"]["steady_state_error_m"].get<double>()), 10e-9);

  // The plugin as a swap's target and tuned live, beside the built-in (3.12).
  write_file(dir + "/swap.yaml",
             "scenario: swap_to_plugin\nplant: bearing\nmode: lockstep\ntransport: fastdds\nduration_s: 1.0\nsample_rate_hz: 5000\n"
             "controller: leadlag_3_12\ncontroller_client: {name: leadlag, strength: 10}\n"
             "extra_controllers:\n  - {controller: " + kSource + "/examples/custom_controller/bearing_pid.yaml, name: pid, role: shadow, strength: 5}\n"
             "swaps:\n  - {at_s: 0.5, to: pid, previous: standby}\n"
             "tunings:\n  - {at_s: 0.75, controller: pid, set: {params.kp_a_per_m: 9500}}\n"
             "reference: {type: step, initial_m: 0, final_m: 25.0e-6, step_time_s: 0.2}\n");
  const Result swap = run(kBin + "/hilnet run " + dir + "/swap.yaml --out " + dir + "/swap --set extra_controllers.0.controller_params.library=" +
                          build + "/libbearing_pid.so");
  ASSERT_EQ(swap.exit_code, 0) << swap.output;
  std::ifstream summary_in(dir + "/swap/summary.json");
  const auto w = nlohmann::json::parse(summary_in);
  EXPECT_EQ(w["applied_commands_by_controller"]["2"], 2500) << w["applied_commands_by_controller"].dump();
  EXPECT_FALSE(w["contact"].get<bool>());
  std::ifstream pid_in(dir + "/swap/controller_stats_pid.json");
  const auto pid = nlohmann::json::parse(pid_in);
  EXPECT_EQ(pid["final_role"], "active");
  EXPECT_EQ(pid["parameters_switched_at_seq"], 3750);  // the new gain from 0.75 s on
  ASSERT_EQ(pid["requests"].size(), 2u) << pid["requests"].dump();
  EXPECT_EQ(pid["requests"][1]["result"], "ok");

  // Its parameters, checked by the plugin with hilnet's one-line errors.
  const std::string check = kBin + "/hilnet check " + kSource + "/examples/custom_controller/bearing_step.yaml" + library;
  EXPECT_NE(one_line(run(check + " --set controller_params.params.kp_a_per_m=-1"))
                .find("bearing_pid.yaml: controller_params.params.kp_a_per_m: value -1 is out of range [0, 1e+09]"),
            std::string::npos);
  EXPECT_NE(one_line(run(check + " --set controller_params.params.kq=1")).find("controller_params.params.kq: unknown key"),
            std::string::npos);
  // A live request may tune it, never load other code.
  EXPECT_NE(one_line(run(kBin + "/hilnet check " + dir + "/swap.yaml --set tunings.0.set.library=1"))
                .find("tunings[0].set.library: cannot change while running"),
            std::string::npos);
}

// A plant of one's own: the voice-coil plugin of examples/custom_plant built
// against an installed hilnet, closed by the Python PID beside it. Lockstep
// over DDS equals in process byte for byte; real time over DDS settles; the
// plugin reads its params with hilnet's one-line errors, and built-in
// controllers refuse a plant they were not designed for.
TEST(Extending, APlantPluginBuiltAgainstTheInstalledHilnetClosesTheLoopWithAPythonLaw) {
  const std::string dir = run_dir("plant_plugin");
  const std::string prefix = dir + "/prefix", build = dir + "/build";
  const Result install = run("HILNET_BUILD_DIR=" + kBuild + " bash " + kSource + "/hilnet install --prefix " + prefix);
  ASSERT_EQ(install.exit_code, 0) << install.output;
  const Result configure = run("cmake -S " + kSource + "/examples/custom_plant -B " + build + " -DCMAKE_PREFIX_PATH=" + prefix);
  ASSERT_EQ(configure.exit_code, 0) << configure.output;
  const Result compile = run("cmake --build " + build);
  ASSERT_EQ(compile.exit_code, 0) << compile.output;
  const std::string library = " --set plant.library=" + build + "/libvoice_coil.so";
  const std::string scenario = kPlantExample + "voice_coil_step.yaml";

  const std::string lockstep_dir = run_dir("plant_plugin_lockstep");
  const auto lockstep = hilnet_run(scenario, lockstep_dir, library + " --set mode=lockstep");
  EXPECT_EQ(lockstep["plant"], "voice_coil");
  EXPECT_EQ(lockstep["controller"], "voice_coil_pid");
  EXPECT_FALSE(lockstep["contact"].get<bool>());
  ASSERT_FALSE(lockstep["metrics"]["settling_time_s"].is_null()) << lockstep["metrics"].dump();
  std::cout << "voice coil, lockstep: overshoot " << lockstep["metrics"]["overshoot_pct"] << " %, settling "
            << lockstep["metrics"]["settling_time_s"] << " s\n";
  EXPECT_LT(lockstep["metrics"]["settling_time_s"].get<double>(), 0.1);
  EXPECT_LT(std::fabs(lockstep["metrics"]["steady_state_error_m"].get<double>()), 0.2e-6);  // two encoder lines
  for (const std::string plot : {"position_m.png", "commands.png"}) {
    EXPECT_TRUE(fs::exists(lockstep_dir + "/" + plot)) << plot;
  }
  const std::string inprocess_dir = run_dir("plant_plugin_inprocess");
  hilnet_run(scenario, inprocess_dir, library + " --set mode=inprocess");
  std::ifstream a(lockstep_dir + "/samples.csv"), b(inprocess_dir + "/samples.csv");
  const std::string over_dds((std::istreambuf_iterator<char>(a)), {}), in_process((std::istreambuf_iterator<char>(b)), {});
  EXPECT_GT(over_dds.size(), 1000u);
  EXPECT_TRUE(over_dds == in_process) << "lockstep over DDS and in process differ";

  const auto rt = realtime_run_without_host_stall(scenario, "plant_plugin_rt", library);
  EXPECT_FALSE(rt["contact"].get<bool>());
  EXPECT_EQ(rt["watchdog_trips"], 0);
  ASSERT_FALSE(rt["metrics"]["settling_time_s"].is_null());
  EXPECT_LT(rt["metrics"]["settling_time_s"].get<double>(), 0.1);

  const std::string check = kBin + "/hilnet check " + kSource + "/examples/custom_plant/voice_coil_step.yaml" + library;
  EXPECT_NE(one_line(run(check + " --set plant.params.mass_kg=-1"))
                .find("voice_coil_step.yaml: plant.params.mass_kg: value -1 is out of range [0.001, 100]"),
            std::string::npos);
  EXPECT_NE(one_line(run(check + " --set plant.params.mas=1")).find("plant.params.mas: unknown key"), std::string::npos);
  EXPECT_NE(one_line(run(check + " --set controller=leadlag_3_12 --set sample_rate_hz=5000"))
                .find("controller does not fit the plant: a bearing controller, plant is 'voice_coil'"),
            std::string::npos);
}

// A library that says it was built against another plugin ABI is refused
// before anything runs, in one line naming both versions.
TEST(Extending, APluginOfAnotherAbiIsRefusedInOneLine) {
  const std::string dir = run_dir("abi");
  write_file(dir + "/abi0.cc",
             "#include <cstdint>\nextern \"C\" uint32_t hilnet_plugin_abi_version() { return 0; }\n"
             "extern \"C\" void* hilnet_plugin_create() { return nullptr; }\n");
  ASSERT_EQ(run("g++ -shared -fPIC -o " + dir + "/libabi0.so " + dir + "/abi0.cc").exit_code, 0);
  write_file(dir + "/none.cc", "int not_a_plugin() { return 1; }\n");
  ASSERT_EQ(run("g++ -shared -fPIC -o " + dir + "/libnone.so " + dir + "/none.cc").exit_code, 0);
  const std::string check = kBin + "/hilnet check " + kSource + "/examples/custom_controller/bearing_step.yaml --set controller_params.library=";
  Result r = run(check + dir + "/libabi0.so");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("libabi0.so was built against hilnet controller plugin ABI 0, this hilnet has ABI 1"), std::string::npos);
  r = run(check + dir + "/libnone.so");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("libnone.so is not a hilnet controller plugin"), std::string::npos);
  r = run(check + dir + "/missing.so");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("controller_params.library: no file " + dir + "/missing.so"), std::string::npos);
  // A plant plugin: the same rule, its own symbols.
  write_file(dir + "/plant_abi0.cc",
             "#include <cstdint>\nextern \"C\" uint32_t hilnet_plant_plugin_abi_version() { return 0; }\n"
             "extern \"C\" void* hilnet_plant_plugin_create() { return nullptr; }\n");
  ASSERT_EQ(run("g++ -shared -fPIC -o " + dir + "/libplant_abi0.so " + dir + "/plant_abi0.cc").exit_code, 0);
  const std::string plant_check = kBin + "/hilnet check " + kSource + "/examples/custom_plant/voice_coil_step.yaml --set plant.library=";
  r = run(plant_check + dir + "/libplant_abi0.so");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("libplant_abi0.so was built against hilnet plant plugin ABI 0, this hilnet has ABI 1"), std::string::npos);
  r = run(plant_check + dir + "/libabi0.so");  // a controller plugin is no plant
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("libabi0.so is not a hilnet plant plugin (no HILNET_PLANT_PLUGIN in it)"), std::string::npos);
}

// The Python law closes the loop: in lockstep at 5 kHz, and in real time at
// 1 kHz, a rate its step leaves room for on this machine.
TEST(Extending, APythonLawClosesTheLoopInLockstepAndInRealTime) {
  const auto lockstep = hilnet_run(kPythonExample + "bearing_step.yaml", run_dir("python_lockstep"), "--set mode=lockstep");
  EXPECT_EQ(lockstep["controller"], "lead_pi");
  EXPECT_EQ(lockstep["controller_law"]["type"], "python");
  EXPECT_FALSE(lockstep["contact"].get<bool>());
  ASSERT_FALSE(lockstep["metrics"]["settling_time_s"].is_null());
  // The same law as (3.12) in SI units: its figures (rise 5 ms, settling 21 ms).
  const auto builtin = hilnet_run("bearing_step.yaml", run_dir("builtin_lockstep"), "--set mode=lockstep");
  EXPECT_NEAR(lockstep["metrics"]["rise_time_s"].get<double>(), builtin["metrics"]["rise_time_s"].get<double>(), 0.5e-3);
  EXPECT_NEAR(lockstep["metrics"]["settling_time_s"].get<double>(), builtin["metrics"]["settling_time_s"].get<double>(), 1e-3);
  EXPECT_LT(std::fabs(lockstep["metrics"]["steady_state_error_m"].get<double>()), 10e-9);

  const auto rt = realtime_run_without_host_stall(kPythonExample + "bearing_step_1khz.yaml", "python_rt", "");
  EXPECT_FALSE(rt["contact"].get<bool>());
  EXPECT_EQ(rt["watchdog_trips"], 0);
  ASSERT_FALSE(rt["metrics"]["settling_time_s"].is_null());
  EXPECT_LT(std::fabs(rt["metrics"]["steady_state_error_m"].get<double>()), 10e-9);
}

// A live swap from the built-in lead-lag (3.12) to the Python law in the
// middle of the 40 Hz sine, then its gain tuned live, without a restart.
// Against the run whose swap comes only at the end: the swap's own transient.
TEST(Extending, SwapsLiveFromTheBuiltInLeadLagToThePythonLaw) {
  const std::string swapped = run_dir("python_swap"), late = run_dir("python_swap_late");
  const auto s = hilnet_run(kPythonExample + "bearing_swap.yaml", swapped);
  hilnet_run(kPythonExample + "bearing_swap.yaml", late, "--set swaps.0.at_s=0.99 --set tunings.0.at_s=0.995");
  EXPECT_EQ(s["applied_commands_by_controller"]["1"], 2500) << s["applied_commands_by_controller"].dump();
  EXPECT_EQ(s["applied_commands_by_controller"]["2"], 2500);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  std::ifstream in(swapped + "/controller_stats_lead_pi.json");
  const auto c = nlohmann::json::parse(in);
  EXPECT_EQ(c["parameters_switched_at_seq"], 3750);
  const double transient_m = max_difference(swapped + "/samples.csv", late + "/samples.csv", "position_m", 0.5, 0.55);
  const double after_m = max_difference(swapped + "/samples.csv", late + "/samples.csv", "position_m", 0.6, 0.75);
  std::cout << "swap transient " << transient_m * 1e6 << " um, after it " << after_m * 1e6 << " um\n";
  // Measured 0.729 um on a 50 um sine, on every run since lockstep hands the
  // shadow every sample (0.20-0.73 um before, as it skipped some under load).
  EXPECT_LT(transient_m, 0.75e-6);
  EXPECT_LT(after_m, 0.1e-6);     // the same law as (3.12): 0.023 um apart
}

// A module with a syntax error, a class that refuses its parameters, and a
// step that returns the wrong shape mid-run: each one line; the last leaves
// the plant safe (the watchdog, 20 ms later) and logged.
TEST(Extending, PythonErrorsGetOneLineAndAFailureMidRunLeavesThePlantSafe) {
  const std::string dir = run_dir("python_errors");
  write_file(dir + "/broken.py", "class Broken:\n    def step(self, t_s, y r, seq):\n        return y\n");
  const std::string check = kBin + "/hilnet check " + kSource + "/examples/python_controller/bearing_step.yaml";
  Result r = run(check + " --set controller_params.module=" + dir + "/broken.py --set controller_params.class=Broken");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("module: cannot import " + dir + "/broken.py: broken.py:2: SyntaxError: invalid syntax"), std::string::npos);
  r = run(check + " --set controller_params.params.kp_a_per_m=-3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(one_line(r).find("LeadPI(params, plant) failed: lead_pi.py:"), std::string::npos);
  EXPECT_NE(r.output.find("ValueError: kp_a_per_m must be > 0"), std::string::npos);

  write_file(dir + "/wrong_shape.py",
             "import sys\nsys.path.insert(0, '" + kSource + "/examples/python_controller')\nimport numpy as np\nfrom lead_pi import LeadPI\n\n"
             "class ThreeAfterOneSecond(LeadPI):\n    def step(self, t_s, y, r, seq):\n        u = super().step(t_s, y, r, seq)\n"
             "        return u if t_s < 1.0 else np.append(u, 0.0)\n");
  write_file(dir + "/wrong_shape.yaml",
             "scenario: wrong_shape\nplant: bearing\nmode: lockstep\ntransport: fastdds\nduration_s: 1.5\nsample_rate_hz: 5000\n"
             "controller:\n  type: python\n  name: three\n  sample_rate_hz: 5000\n  module: wrong_shape.py\n  class: ThreeAfterOneSecond\n"
             "  params: {kp_a_per_m: 4161, ki_a_per_m_s: 8.301e5, lead_zero_hz: 27.93, lead_pole_hz: 580.9}\n"
             "reference: {type: step, initial_m: 0, final_m: 25.0e-6, step_time_s: 0.5}\nwatchdog: {timeout_s: 0.02}\n");
  // A json.py where hilnet runs and beside the module shadows nothing hilnet imports.
  write_file(dir + "/json.py", "raise RuntimeError('the standard library was shadowed')\n");
  r = run("cd " + dir + " && " + kBin + "/hilnet check " + dir + "/wrong_shape.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string expected = "wrong_shape.py: ThreeAfterOneSecond.step returned shape (3,), expected (2,)";
  for (const std::string mode : {"lockstep", "inprocess"}) {
    const std::string out = dir + "/" + mode;
    r = run(kBin + "/hilnet run " + dir + "/wrong_shape.yaml --out " + out + " --set mode=" + mode);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    std::ifstream in(out + "/summary.json");
    ASSERT_TRUE(in) << mode;
    const auto s = nlohmann::json::parse(in);
    EXPECT_EQ(s["law_failure"]["at_seq"], 5000) << s["law_failure"].dump();
    EXPECT_NE(s["law_failure"]["error"].get<std::string>().find(expected), std::string::npos);
    EXPECT_EQ(s["watchdog_trips"], 1) << mode;
    EXPECT_NEAR(s["watchdog_trip_s"].get<double>(), 1.02, 1e-3) << mode;  // coils off 20 ms after the last command
    EXPECT_FALSE(s["contact"].get<bool>()) << mode;
  }
  EXPECT_NE(file_text(dir + "/lockstep/controller_client.log").find(expected), std::string::npos);
}

}  // namespace
