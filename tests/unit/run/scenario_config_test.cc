// Bad input fails before anything starts, in one line naming file, key and problem.
#include "common/yaml_json.h"
#include "controller_client/controller_config.h"
#include "run/run_config.h"
#include "run/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

class ScenarioConfig : public ::testing::Test {
 protected:
  std::string dir = (fs::temp_directory_path() / ("hilnet_cfg_" + std::to_string(::getpid()))).string();
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string base() const {
    return "scenario: t\nplant: bearing\nmode: lockstep\nduration_s: 0.1\ncontroller: leadlag_3_12\n";
  }
  // The error text of loading, or "" when it loads.
  std::string error_of(const std::string& yaml, std::vector<std::string> sets = {}) {
    const std::string path = write("s.yaml", yaml);
    try {
      load_scenario(path, sets);
      return "";
    } catch (const ConfigError& e) {
      return e.what();
    }
  }
};

TEST_F(ScenarioConfig, ShippedScenariosLoad) {
  for (const char* name : {"bearing_step.yaml", "bearing_step_lockstep.yaml"}) {
    const Scenario s = load_scenario(source_dir() + "/deploy/scenarios/" + name, {});
    EXPECT_EQ(s.controller().name, "leadlag_3_12");
    EXPECT_EQ(s.session.samples, 15000u);
  }
}

// The stepper's friction model and the exposure window's placement: each
// misfit named in one line; the shipped scenario takes both options.
TEST_F(ScenarioConfig, TheStepperFrictionModelAndTheExposureWindowAreChecked) {
  const std::string lqg = source_dir() + "/deploy/scenarios/stepper_lqg.yaml";
  auto error = [&](std::vector<std::string> sets) {
    try {
      load_scenario(lqg, sets);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(error({"stepper.friction.model=sign"}), "");
  EXPECT_EQ(error({"stepper.friction.model=viscous_sign", "stepper.friction.viscous_n_s_per_m=80"}), "");
  EXPECT_EQ(error({"stepper.friction.model=viscous_sign"}),
            lqg + ": stepper.friction.viscous_n_s_per_m: model viscous_sign needs a viscous coefficient > 0");
  EXPECT_EQ(error({"stepper.friction.viscous_n_s_per_m=80"}), lqg + ": stepper.friction.viscous_n_s_per_m: applies to model viscous_sign only");
  EXPECT_NE(error({"stepper.friction.model=stiction"}).find("stepper.friction.model"), std::string::npos);
  EXPECT_NE(error({"stepper.friction_n=5"}).find("stepper.friction_n"), std::string::npos);  // moved to friction.coulomb_n
  // stepper_lqg.yaml allows 100 ms of settling; a window before the next step has none to allow.
  EXPECT_NE(error({"reference.exposure_window=before_next_step"}).find("reference.exposure_delay_s: applies to exposure_window: after_rise only"),
            std::string::npos);
  EXPECT_EQ(error({"reference.exposure_window=before_next_step", "reference.exposure_delay_s=null"}), "");
  const Scenario s = load_scenario(lqg, {"stepper.friction.model=sign", "reference.exposure_window=before_next_step",
                                         "reference.exposure_delay_s=null"});
  EXPECT_EQ(s.stepper.friction.model, StepperFriction::Model::kSign);
  EXPECT_EQ(s.controller().reference.exposure_window, ReferenceSettings::ExposureWindow::kBeforeNextStep);
  EXPECT_EQ(s.controller().name, "stepper_lqg_y2_integrator");  // the shipped default meets the spec
}

// redundancy: hot_standby adds the first controller's law as a standby, the
// two loops pinned to different CPUs; anything else is named in one line.
TEST_F(ScenarioConfig, AHotStandbyIsTheSameLawAtALowerStrengthOnTheOtherCpu) {
  const std::string path = write("s.yaml", base() + "redundancy: hot_standby\n");
  const Scenario s = load_scenario(path, {});
  ASSERT_EQ(s.controllers.size(), 2u);
  const ControllerSlot &owner = s.controllers[0], &standby = s.controllers[1];
  EXPECT_EQ(standby.name, "leadlag_3_12_standby");
  EXPECT_EQ(standby.role, ControllerRole::kStandby);
  EXPECT_EQ(standby.settings.type, owner.settings.type);
  EXPECT_EQ(standby.params, owner.params);
  EXPECT_LT(standby.strength, owner.strength);
  EXPECT_NE(standby.settings.controller_id, owner.settings.controller_id);
  EXPECT_EQ(owner.cpu, 0);
  EXPECT_EQ(standby.cpu, 1);
  const Scenario pinned = load_scenario(path, {"realtime.controller_thread.cpu=1"});
  EXPECT_EQ(pinned.controllers[0].cpu, 1);
  EXPECT_EQ(pinned.controllers[1].cpu, 0);
  EXPECT_EQ(load_scenario(write("n.yaml", base()), {}).controllers.size(), 1u);
  const std::string e = error_of(base() + "redundancy: triple\n");
  EXPECT_NE(e.find("s.yaml: redundancy:"), std::string::npos) << e;
}

TEST_F(ScenarioConfig, OverridingAnExtraControllersNameReadsItsFile) {
  // --set extra_controllers.0.controller=X used to keep the old file's parameters.
  const std::string path = source_dir() + "/deploy/scenarios/bearing_swap_run.yaml";
  const Scenario s = load_scenario(path, {"extra_controllers.0.controller=leadlag_3_13"});
  ASSERT_EQ(s.controllers.size(), 2u);
  EXPECT_EQ(s.controllers[1].settings.file, source_dir() + "/deploy/controllers/leadlag_3_13.yaml");
  EXPECT_EQ(s.controllers[1].params.value("gain", 0.0), 34.8557);
}

TEST_F(ScenarioConfig, ATuningNamesAControllerAndItsParameters) {
  const std::string tune = "tunings:\n  - {at_s: 0.05, controller: leadlag_3_12, set: {gain: 30}}\n";
  EXPECT_EQ(error_of(base() + tune), "");
  std::string e = error_of(base() + "tunings:\n  - {at_s: 0.05, controller: leadlag_3_12, set: {gian: 30}}\n");
  EXPECT_NE(e.find("s.yaml: tunings[0].set.gian: no such parameter in"), std::string::npos) << e;
  e = error_of(base() + "tunings:\n  - {at_s: 0.05, controller: nobody, set: {gain: 30}}\n");
  EXPECT_NE(e.find("s.yaml: tunings[0].controller: no controller named 'nobody'"), std::string::npos) << e;
  e = error_of(base() + "tunings:\n  - {at_s: 0.05, controller: leadlag_3_12, set: {gain: high}}\n");
  EXPECT_NE(e.find("s.yaml: tunings[0].set.gain: expected a number"), std::string::npos) << e;
}

// A tuning (and a live `hilnet control set`, through the same rule) names an
// existing number by plain names, never what the law is: "type." once
// reached `type` through the dotted-key helpers while the check saw "type.".
TEST_F(ScenarioConfig, ATuningCannotReachWhatTheLawIsByAnotherSpelling) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"type.", "not a parameter name"},           {"sample_rate_hz.", "not a parameter name"},
      {".gain", "not a parameter name"},           {"gain..x", "not a parameter name"},
      {"type", "cannot change while running"},     {"sample_rate_hz", "cannot change while running"},
      {"library", "cannot change while running"},  {"name", "cannot change while running"},
  };
  for (const auto& [key, problem] : cases) {
    const std::string e = error_of(base() + "tunings:\n  - {at_s: 0.05, controller: leadlag_3_12, set: {\"" + key + "\": 30}}\n");
    EXPECT_NE(e.find("tunings[0].set." + key + ": " + problem), std::string::npos) << key << ": " << e;
  }
  // A mapping is not a tunable value either (it would replace a whole section).
  const nlohmann::json params = {{"gain", 25}, {"params", {{"kp", 1.0}}}};
  EXPECT_EQ(tuning_problem(params, "params"), "not a number: only numbers and booleans are tuned");
  EXPECT_EQ(tuning_problem(params, "params.kp"), "");
  EXPECT_EQ(tuning_problem(params, "gain"), "");
}

// The counterpart: without the rule, the dotted-key helpers take "library."
// for "library" and a request would replace the code a controller loads.
TEST_F(ScenarioConfig, WithoutTheTuningRuleATrailingDotReachesTheLibrary) {
  nlohmann::json params = {{"type", "plugin"}, {"library", "/good/libpid.so"}, {"params", {{"kp", 1.0}}}};
  ASSERT_TRUE(has_dotted(params, "library."));
  set_dotted(params, "library.", "/tmp/evil.so");
  EXPECT_EQ(params["library"], "/tmp/evil.so");
  EXPECT_EQ(tuning_problem(params, "library."), "not a parameter name");  // what the rule says to it
}

TEST_F(ScenarioConfig, WrongType) {
  const std::string e = error_of(base() + "bearing:\n  mass_kg: heavy\n");
  EXPECT_NE(e.find("s.yaml: bearing.mass_kg: expected a number"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST_F(ScenarioConfig, MissingKey) {
  const std::string e = error_of("scenario: t\nplant: bearing\nmode: lockstep\ncontroller: leadlag_3_12\n");
  EXPECT_NE(e.find("s.yaml: duration_s: missing required key"), std::string::npos) << e;
}

TEST_F(ScenarioConfig, UnknownKeyAnywhere) {
  EXPECT_NE(error_of(base() + "duration: 3\n").find("s.yaml: duration: unknown key"), std::string::npos);
  EXPECT_NE(error_of(base() + "bearing:\n  probe:\n    gain: 1\n").find("bearing.probe.gain: unknown key"),
            std::string::npos);
  const std::string e = error_of(base(), {"watchdog.timeoutt_s=1"});
  EXPECT_NE(e.find("watchdog.timeoutt_s: unknown key"), std::string::npos) << e;
}

TEST_F(ScenarioConfig, OutOfRange) {
  const std::string e = error_of(base() + "bearing:\n  mass_kg: -1\n");
  EXPECT_NE(e.find("bearing.mass_kg: value -1 is out of range"), std::string::npos) << e;
  EXPECT_NE(error_of(base() + "mode: fast\n").find("mode"), std::string::npos);
}

TEST_F(ScenarioConfig, BadControllerFileNamesThatFile) {
  write("bad_ctl.yaml", "type: lead_lag\nname: x\nsample_rate_hz: 5000\ngain: 1\nlag_zero: 0.9\nlead_zero: 0.9\n");
  const std::string e = error_of("scenario: t\nplant: bearing\nmode: lockstep\nduration_s: 1\ncontroller: bad_ctl.yaml\n");
  EXPECT_NE(e.find("bad_ctl.yaml: controller_params.lead_pole: missing required key"), std::string::npos) << e;
}

TEST_F(ScenarioConfig, SetOverridesAnyKey) {
  const std::string path = write("s.yaml", base());
  const Scenario s = load_scenario(path, {"duration_s=1", "bearing.mass_kg=1.25", "controller_params.gain=30"});
  EXPECT_EQ(s.session.samples, 5000u);
  EXPECT_DOUBLE_EQ(s.bearing.mass_kg, 1.25);
  EXPECT_DOUBLE_EQ(s.controller().bearing.lead_lag.gain, 30.0);
  EXPECT_NE(error_of(base(), {"duration_s"}).find("expected key=value"), std::string::npos);
}

TEST_F(ScenarioConfig, SlidingLambdaAboveTheSamplingBoundIsRefusedUnlessAllowed) {
  const std::string e = error_of(base(), {"controller=sliding_mass", "controller_params.lambda_rad_s=1200"});
  EXPECT_NE(e.find("sliding_mass.yaml: sliding control: lambda_rad_s 1200"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds the sampling bound 1000"), std::string::npos) << e;
  EXPECT_EQ(error_of(base(), {"controller=sliding_mass", "controller_params.lambda_rad_s=1200",
                              "controller_params.allow_lambda_above_sampling_bound=true"}),
            "");
}

TEST_F(ScenarioConfig, RateMismatchIsRefused) {
  const std::string e = error_of(base() + "sample_rate_hz: 2000\n");
  EXPECT_NE(e.find("sample_rate_hz: controller designed for 5000"), std::string::npos) << e;
}

TEST_F(ScenarioConfig, AnIntegrationStepTooLongForTheAmplifierIsRefused) {
  // Plain RK4 through the 12 kHz amplifier lag at 1 kHz and 20 substeps: 50 us
  // steps, beyond the 37 us RK4 is stable for.
  const std::string slow = "scenario: t\nplant: bearing\nmode: lockstep\nduration_s: 0.1\nsample_rate_hz: 1000\ncontroller: leadlag_1khz\n";
  const std::string e = error_of(slow + "bearing:\n  integrator: rk4\n  substeps: 20\n");
  EXPECT_NE(e.find("bearing.substeps: RK4 step 1/(1000 Hz x 20) = 50 us is unstable for the 12 kHz amplifier lag"),
            std::string::npos) << e;
  EXPECT_NE(e.find("set bearing.substeps to 28 or more"), std::string::npos) << e;
  EXPECT_EQ(error_of(slow + "bearing:\n  integrator: rk4\n  substeps: 28\n"), "");
  // The exact-current integrator leaves the amplifier out of RK4: the 670 Hz
  // filter is then the fastest pole, and 4 substeps of 250 us are stable.
  EXPECT_EQ(error_of(slow), "");
  const std::string fast_mode = error_of(slow + "bearing:\n  structural_mode: {enabled: true, frequency_hz: 5000}\n");
  EXPECT_NE(fast_mode.find("unstable for the 5 kHz structural mode"), std::string::npos) << fast_mode;
}

TEST_F(ScenarioConfig, HostsNeedAnAddressForEveryProcessAndADiscovery) {
  const std::string two = base() + "extra_controllers:\n  - {controller: leadlag_3_12, name: b}\n";
  const std::string hosts = "hosts:\n  plant: {address: 10.77.0.1}\n  leadlag_3_12: {address: 10.77.0.2}\n";
  EXPECT_NE(error_of(two + hosts).find("dds.discovery: loopback cannot reach other hosts"), std::string::npos);
  const std::string ds = "dds:\n  discovery: discovery_server\n";
  EXPECT_NE(error_of(two + hosts + ds).find("hosts: no host for 'b'"), std::string::npos);
  EXPECT_NE(error_of(two + hosts + "  b: {address: 10.77.0.300}\n" + ds).find("hosts.b.address: address: '10.77.0.300' is not an IPv4 address"),
            std::string::npos);
  EXPECT_NE(error_of(base() + ds).find("dds.discovery: discovery_server needs hosts:"), std::string::npos);
  EXPECT_EQ(error_of(two + hosts + "  b: {address: 10.77.0.3}\n" + ds), "");
  // Initial peers on either vendor, the same on every host; a discovery server is Fast DDS's.
  const std::string three = two + hosts + "  b: {address: 10.77.0.3}\n";
  EXPECT_EQ(error_of(three + "dds:\n  discovery: initial_peers\n", {"transport=cyclonedds"}), "");
  EXPECT_NE(error_of(three + ds, {"transport=cyclonedds"}).find("dds.discovery: discovery_server is Fast DDS's"), std::string::npos);
  EXPECT_NE(error_of(three + "dds:\n  discovery: initial_peers\n", {"extra_controllers.0.transport=cyclonedds"})
                .find("hosts: separate hosts need the same transport for every process"),
            std::string::npos);
}

}  // namespace
// On the bus: every controller a node 1..7 with a one-byte strength, faults
// that name their node, bus-off only in real time, no DDS-Security.
TEST_F(ScenarioConfig, ABusCarriesUpToSevenNodesAndItsFaultsNameThem) {
  const std::string two = base() + "transport: socketcan\ncontroller_client: {name: a, strength: 10}\n"
                          "extra_controllers: [{controller: leadlag_3_12, name: b, role: standby, strength: 5}]\n";
  EXPECT_EQ(error_of(two + "swaps: [{at_s: 0.05, to: b}]\n"), "");
  const std::string id = error_of(two, {"extra_controllers.0.id=8"});
  EXPECT_NE(id.find("controller 'b': id 8: a node of the bus is 1..7"), std::string::npos) << id;
  const std::string strength = error_of(two, {"controller_client.strength=255", "swaps=[{at_s: 0.05, to: b}]"});
  EXPECT_NE(strength.find("strength 255: on the bus a strength and the swaps' bids above it fit in one byte"), std::string::npos)
      << strength;
  const std::string secured = error_of(two, {"security=on"});
  EXPECT_NE(secured.find("transport: socketcan has no DDS-Security"), std::string::npos) << secured;
  EXPECT_EQ(error_of(two, {"can.faults.corrupt_rate=0.01", "can.faults.burst_frames=3", "can.faults.seed=9"}), "");
  const std::string rate = error_of(two, {"can.faults.drop_rate=0.9"});
  EXPECT_NE(rate.find("can.faults.drop_rate"), std::string::npos) << rate;
  const std::string nobody = error_of(two, {"mode=realtime", "can.faults.bus_off=[{node: c, at_s: 0.05, duration_s: 0.01}]"});
  EXPECT_NE(nobody.find("can.faults.bus_off[0].node: no controller named 'c'"), std::string::npos) << nobody;
  EXPECT_EQ(error_of(two, {"mode=realtime", "can.faults.bus_off=[{node: plant, at_s: 0.05, duration_s: 0.01}]"}), "");
  const std::string lockstep = error_of(two, {"can.faults.bus_off=[{node: b, at_s: 0.05, duration_s: 0.01}]"});
  EXPECT_NE(lockstep.find("can.faults.bus_off: needs mode: realtime"), std::string::npos) << lockstep;
  // A hung agent: a controller's heartbeats stop, its loop goes on; the plant has none to stop.
  EXPECT_EQ(error_of(two, {"mode=realtime", "can.faults.heartbeat_loss=[{node: b, at_s: 0.05, duration_s: 0.5}]",
                           "can.heartbeat_timeout_s=0.5"}), "");
  const std::string plant_beat = error_of(two, {"mode=realtime", "can.faults.heartbeat_loss=[{node: plant, at_s: 0.05, duration_s: 0.5}]"});
  EXPECT_NE(plant_beat.find("can.faults.heartbeat_loss[0].node: the plant sends no heartbeat"), std::string::npos) << plant_beat;
  const std::string overlap = error_of(two, {"mode=realtime", "can.faults.heartbeat_loss=[{node: b, at_s: 0.05, duration_s: 0.5}, {node: b, at_s: 0.06, duration_s: 0.1}]"});
  EXPECT_NE(overlap.find("can.faults.heartbeat_loss: two windows of one node overlap"), std::string::npos) << overlap;
  const std::string fast = error_of(two, {"mode=realtime", "can.heartbeat_timeout_s=0.3"});  // a lost beat would trip it
  EXPECT_NE(fast.find("can.heartbeat_timeout_s: 0 (no consumer) or at least 0.5 s"), std::string::npos) << fast;
  EXPECT_NE(error_of(two, {"can.heartbeat_timeout_s=61"}).find("can.heartbeat_timeout_s"), std::string::npos);
  const std::string lockstep_loss = error_of(two, {"can.faults.heartbeat_loss=[{node: b, at_s: 0.05, duration_s: 0.5}]"});
  EXPECT_NE(lockstep_loss.find("can.faults.heartbeat_loss: needs mode: realtime"), std::string::npos) << lockstep_loss;
  // In lockstep the consumer is off: the plant's reply timeout is its watchdog.
  const std::string path = write("two.yaml", two);
  EXPECT_EQ(load_scenario(path, {}).can.heartbeat_timeout_s, 0.0);
  EXPECT_EQ(load_scenario(path, {"mode=realtime"}).can.heartbeat_timeout_s, 0.5);
  EXPECT_EQ(load_scenario(path, {"mode=realtime", "can.heartbeat_timeout_s=0"}).can.heartbeat_timeout_s, 0.0);
}

// A secured scenario that names no vendor runs on Cyclone DDS with its RTPS
// messages signed with origin authentication: the only vendor here whose
// DDS-Security refuses forged measurements and commands (docs/security.md).
// A vendor or a protection the scenario names is kept; on Fast DDS the
// default stays access control only, which is all that holds there.
TEST_F(ScenarioConfig, ASecuredRunAuthenticatesItsMeasurementsAndCommandsByDefault) {
  using Protection = SecuritySettings::Protection;
  const std::string path = write("secured.yaml", base());
  const Scenario open = load_scenario(path, {});
  EXPECT_EQ(open.transport, TransportKind::kFastDds);
  const Scenario secured = load_scenario(path, {"security=on"});
  EXPECT_EQ(secured.transport, TransportKind::kCycloneDds);
  EXPECT_EQ(secured.security.periodic, Protection::kRtpsOrigin);
  const Scenario on_fastdds = load_scenario(path, {"security=on", "transport=fastdds"});
  EXPECT_EQ(on_fastdds.transport, TransportKind::kFastDds);
  EXPECT_EQ(on_fastdds.security.periodic, Protection::kNone);
  EXPECT_EQ(load_scenario(path, {"security=on", "security.protection.periodic=none"}).security.periodic, Protection::kNone);
  EXPECT_EQ(load_scenario(path, {"security=on", "security.protection.periodic=origin"}).security.periodic, Protection::kOrigin);
  EXPECT_EQ(load_scenario(path, {"security=on", "transport=fastdds", "security.protection.periodic=encrypt"}).security.periodic,
            Protection::kEncrypt);
  EXPECT_NE(error_of(base(), {"security=on", "security.protection.periodic=mac"}).find("security.protection.periodic"),
            std::string::npos);
}

TEST_F(ScenarioConfig, EachProcessPicksItsDdsVendorAndTheBusStaysTheBus) {
  EXPECT_EQ(error_of(base(), {"transport=cyclonedds"}), "");
  EXPECT_EQ(error_of(base(), {"controller_client.transport=cyclonedds"}), "");
  EXPECT_EQ(error_of(base(), {"dds.wake=listener"}), "");
  const std::string wake = error_of(base(), {"dds.wake=spin"});
  EXPECT_NE(wake.find("dds.wake"), std::string::npos) << wake;
  const std::string bus = error_of(base(), {"transport=socketcan", "controller_client.transport=cyclonedds"});
  EXPECT_NE(bus.find("controller_client.transport: cyclonedds beside a plant on socketcan"), std::string::npos) << bus;
  // DDS-Security on either vendor, not across them (the two fail each other's handshake).
  const std::string secured = error_of(base(), {"security=on", "transport=fastdds", "controller_client.transport=cyclonedds"});
  EXPECT_NE(secured.find("security: on needs every process on one DDS vendor"), std::string::npos) << secured;
  EXPECT_EQ(error_of(base(), {"security.enabled=on", "security.try_across_vendors=true", "transport=fastdds",
                              "controller_client.transport=cyclonedds"}), "");  // the experiment's switch
  EXPECT_EQ(error_of(base(), {"security=on", "transport=cyclonedds"}), "");
  EXPECT_EQ(error_of(base(), {"security=on", "transport=fastdds"}), "");
  // Shared memory on either vendor; on Cyclone (iceoryx) it would bypass DDS-Security.
  EXPECT_EQ(error_of(base(), {"dds.data_sharing=true", "transport=cyclonedds"}), "");
  const std::string bypass = error_of(base(), {"dds.data_sharing=true", "transport=cyclonedds", "security=on"});
  EXPECT_NE(bypass.find("dds.data_sharing: true over transport: cyclonedds (iceoryx) bypasses DDS-Security"),
            std::string::npos) << bypass;
  EXPECT_EQ(error_of(base(), {"dds.data_sharing=true", "transport=fastdds", "security=on"}), "");
  // Cyclone's largest domain id, for both vendors.
  EXPECT_NE(error_of(base(), {"dds.domain_id=231"}).find("dds.domain_id"), std::string::npos);
  EXPECT_EQ(error_of(base(), {"dds.domain_id=230"}), "");
}

}  // namespace hilnet

namespace hilnet {

// hilnet run passes its children the SHA-256 of the configuration it wrote:
// a file swapped before they read it (it names the code they load) is
// refused, naming the file; the one written is taken. Without the hash the
// swapped one is taken: the counterpart.
TEST(RunConfig, AConfigurationThatIsNotTheOneWrittenIsRefused) {
  const std::string path = ::testing::TempDir() + "/run_config_hash.json";
  // What hilnet run writes: a scenario's resolved tree.
  const std::string text = load_scenario(source_dir() + "/deploy/scenarios/bearing_step.yaml", {}).tree.dump(2) + "\n";
  std::ofstream(path) << text;
  const std::string written = sha256_hex(text);
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(load_run_config(path, written).controller().name, "leadlag_3_12");
  // Swapped for another scenario's (one that names another controller):
  // refused with the hash; the counterpart, read without it as the children
  // did before, takes the swapped controller.
  std::ofstream(path) << load_scenario(source_dir() + "/deploy/scenarios/bearing_scale.yaml", {}).tree.dump(2) + "\n";
  try {
    load_run_config(path, written);
    ADD_FAILURE() << "a changed configuration was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": not the configuration hilnet run wrote"), std::string::npos) << e.what();
  }
  EXPECT_NE(load_run_config(path).controller().name, "leadlag_3_12");
}

}  // namespace hilnet
