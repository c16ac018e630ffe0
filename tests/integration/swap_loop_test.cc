// Live swap and failover over Fast DDS: several controller processes for one
// plant, exclusive ownership deciding whose commands the plant applies.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include <unistd.h>

using namespace hilnet_it;

TEST(SwapLoop, ScheduledSwapInLockstepHandsOverOnceAtItsSample) {
  const std::string dir = run_dir("swap");
  const auto s = hilnet_run("bearing_swap_run.yaml", dir);
  ASSERT_EQ(s["mode"], "lockstep");
  // Exactly one hand-over, lead-lag (id 1) to sliding (id 2), at the swap
  // sample t = 0.5 s (+ d), with no sample left unanswered in between.
  ASSERT_EQ(s["takeovers"].size(), 1u) << s["takeovers"].dump();
  const auto& t = s["takeovers"][0];
  EXPECT_EQ(t["from_id"], 1);
  EXPECT_EQ(t["to_id"], 2);
  EXPECT_EQ(t["samples"], 0);
  EXPECT_NEAR(t["t_s"].get<double>(), 0.5 + 30e-6, 1e-9);
  EXPECT_EQ(s["rejected_commands"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  const auto sliding = read_json(dir + "/controller_stats_sliding.json");
  const auto leadlag = read_json(dir + "/controller_stats.json");
  EXPECT_EQ(sliding["final_role"], "active");
  EXPECT_GT(sliding["final_strength"].get<int>(), 10);  // raised above the lead-lag's for the hand-over
  EXPECT_EQ(leadlag["final_role"], "standby");
  EXPECT_EQ(sliding["takeovers"], 1);
  // The shadow published nothing before the swap: about half the run's samples.
  EXPECT_NEAR(sliding["published"].get<double>(), 2500, 5);
}

TEST(SwapLoop, BumplessUpgradeSwapLeavesTheSineAsItWas) {
  // (3.12) hands the 40 Hz sine to a new instance of (3.12), lockstep. The
  // bumpless shadow computes on the measurements and back-calculates its
  // integral from the applied currents, so the swap leaves the trajectory as
  // it was; started from rest, the new instance knocks the rotor off it.
  const std::string dir = run_dir("swap_upgrade");
  const auto s = hilnet_run("bearing_swap_upgrade.yaml", dir);
  const auto& m = s["metrics"];
  ASSERT_TRUE(m.contains("bumpless") && m.contains("without_bumpless")) << s.dump();
  const double bumpless = m["bumpless"]["swap_transient_m"].get<double>();
  const double cold = m["without_bumpless"]["swap_transient_m"].get<double>();
  std::cout << "swap transient: bumpless " << bumpless * 1e6 << " um, without bumpless " << cold * 1e6 << " um\n";
  // Lockstep: the same figures on every machine and under any load (the
  // samples are pinned in tests/golden/samples_sha256.txt); within 10 %.
  EXPECT_NEAR(bumpless, 33.28e-9, 0.1 * 33.28e-9);
  EXPECT_NEAR(cold, 12.049e-6, 0.1 * 12.049e-6);
  for (const char* run : {"bumpless", "without_bumpless"}) {
    EXPECT_EQ(m[run]["takeovers"], 1) << run;
    EXPECT_FALSE(s["runs"][run]["contact"].get<bool>()) << run;
    // The plant does not wait for a shadow; lockstep still hands it every
    // sample, or its state at the swap would depend on the machine's load
    // (CI, best effort: 1.23 um, and 6.6 um here with two busy loops beside).
    const auto shadow = read_json(dir + "/runs/" + run + "/controller_stats_leadlag_new.json");
    EXPECT_EQ(shadow["samples_missed"], 0) << run;
  }
}

TEST(SwapLoop, ASwapAskedWithoutBumplessIsTheSwapToAControllerBuiltWithoutIt) {
  // The same swap as above, lockstep: asked for without bumpless transfer
  // (swaps[0].bumpless: false, what the scope's "activate cold" and
  // `hilnet control activate ... bumpless=off` send), the warm shadow takes
  // over from a fresh law, byte for byte as a shadow configured without
  // bumpless does; the warm swap is another trajectory.
  const std::string warm_dir = run_dir("swap_warm"), config_dir = run_dir("swap_cold_config"), asked_dir = run_dir("swap_cold_asked");
  const auto warm = hilnet_run("bearing_swap_upgrade_run.yaml", warm_dir);
  const auto config = hilnet_run("bearing_swap_upgrade_run.yaml", config_dir, "--set extra_controllers.0.bumpless=false");
  const auto asked = hilnet_run("bearing_swap_upgrade_run.yaml", asked_dir, "--set swaps.0.bumpless=false");
  const std::string asked_samples = file_text(asked_dir + "/samples.csv");
  ASSERT_FALSE(asked_samples.empty());
  EXPECT_EQ(asked_samples, file_text(config_dir + "/samples.csv"));
  EXPECT_EQ(asked["takeovers"].size(), 1u) << asked.dump();
  // How far the cold swap knocks the rotor off the warm swap's trajectory.
  const auto a = csv_column(asked_dir + "/samples.csv", "true_position_m"), w = csv_column(warm_dir + "/samples.csv", "true_position_m");
  ASSERT_EQ(a.size(), w.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst_m = std::max(worst_m, std::fabs(std::stod(a[i]) - std::stod(w[i])));
  std::cout << "cold swap asked: " << worst_m * 1e6 << " um from the warm swap's trajectory\n";
  EXPECT_NEAR(worst_m, 12.016e-6, 0.1 * 12.016e-6);  // lockstep: the same figure on every machine
  EXPECT_FALSE(asked["contact"].get<bool>());
}

TEST(SwapLoop, ScheduledTuningTakesEffectAtItsSampleWithoutATransientOfItsOwn) {
  // (3.12)'s gain 25 -> 30 at 0.5 s on the 40 Hz sine, lockstep. The new law
  // keeps the lead's state and the integral, so the rotor moves from the
  // gain-25 trajectory to the gain-30 one and strays little beyond them;
  // re-initialised from the applied currents instead, it strayed 14.9 um.
  const auto s = hilnet_run("bearing_tune.yaml", run_dir("tune"));
  ASSERT_EQ(s["study"], "tuning") << s.dump();
  const auto& m = s["metrics"]["tuned"];
  std::cout << "tuning: in effect at sample " << m["switched_at_seq"] << " for " << m["requested_at_seq"]
            << "; beyond both runs " << m["excursion_beyond_both_m"].get<double>() * 1e6 << " um of a "
            << m["trajectory_gap_m"].get<double>() * 1e6 << " um gap\n";
  EXPECT_EQ(m["samples_late"], 0.0);
  // Lockstep: the same figures on every machine; within 10 %. The new gain
  // moves the rotor 4.3 um, and the switch strays 0.67 um beyond both runs.
  EXPECT_NEAR(m["trajectory_gap_m"].get<double>(), 4.3247e-6, 0.1 * 4.3247e-6);
  EXPECT_NEAR(m["excursion_beyond_both_m"].get<double>(), 0.6747e-6, 0.1 * 0.6747e-6);
  EXPECT_FALSE(s["runs"]["tuned"]["contact"].get<bool>());
}

TEST(SwapLoop, BadSwapConfigurationsFailBeforeAnythingStarts) {
  const Result r = run(kBin + "/hilnet check " + kScenarios + "bearing_swap_run.yaml --set mode=inprocess");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("inprocess runs one controller"), std::string::npos) << r.output;
  const Result taken = run(kBin + "/hilnet check " + kScenarios + "bearing_swap_run.yaml --set extra_controllers.0.id=1");
  EXPECT_NE(taken.exit_code, 0);
  EXPECT_NE(taken.output.find("is taken by controller 'leadlag'"), std::string::npos) << taken.output;
  const Result unknown = run(kBin + "/hilnet check " + kScenarios + "bearing_swap_run.yaml --set swaps.0.to=nobody");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.output.find("no controller named 'nobody'"), std::string::npos) << unknown.output;
}

TEST(SwapLoop, HotStandbyTakesOverFromAKilledControllerBeforeTheWatchdog) {
  const auto s = realtime_run_without_host_stall("bearing_failover.yaml", "failover", "");
  ASSERT_TRUE(s.contains("killed_controller_at_s")) << s.dump();
  const double killed = s["killed_controller_at_s"].get<double>();
  // The last hand-over to the standby (id 2) after the kill is the failover.
  const nlohmann::json* failover = nullptr;
  for (const auto& t : s["takeovers"]) {
    if (t["to_id"] == 2 && t["t_s"].get<double>() >= killed) failover = &t;
  }
  ASSERT_NE(failover, nullptr) << s["takeovers"].dump();
  const double samples = (*failover)["samples"].get<double>();
  std::cout << "failover: killed at " << killed << " s, standby in control at " << (*failover)["t_s"] << " s after "
            << samples << " samples without a fresh command\n";
  // Measured 10-26 samples (safety.failover_after_samples is 10); the bound
  // leaves this VM's scheduling 7 ms more, and is well inside the watchdog's 100.
  EXPECT_LE(samples, 60);
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["samples"], 10000);
}

TEST(SwapLoop, OperatorListsTunesAndHandsOverARunningPlant) {
  // hilnet run in the background; hilnet control against it, on its domain.
  // Lockstep: a new participant joining costs the loop milliseconds of CPU on
  // this 2-core VM, which in real time can drop the bearing before the test
  // gets to its point; simulated time does not care. Requests name samples,
  // so they mean the same in both modes. The run must outlast the four
  // hilnet control calls (2-6 s each): on a quiet machine lockstep does 40
  // simulated seconds in about 15 s of wall time, and once ended first
  // (run=0). 120 s of simulated time; the test ends it with Ctrl-C anyway.
  const std::string dir = run_dir("live");
  const std::string domain = std::to_string(150 + ::getpid() % 50);
  const std::string ctl = kBin + "/hilnet control ";
  const std::string at = " --domain " + domain;
  const std::string script =
      "mkdir -p " + dir + "; " + kBin + "/hilnet run " + kScenarios + "bearing_live_control.yaml --out " + dir + " --set dds.domain_id=" + domain + " --set mode=lockstep --set duration_s=120" +
      " > " + dir + ".run.log 2>&1 & run=$!; sleep 2; " +
      ctl + "list bearing --json" + at + " > " + dir + ".list.json; echo list=$?; " +
      ctl + "set bearing leadlag gain=30" + at + "; echo set=$?; " +
      ctl + "set bearing leadlag gain=abc" + at + "; echo bad=$?; " +
      ctl + "activate bearing sliding" + at + "; echo activate=$?; sleep 1; " +
      // Done: Ctrl-C ends the run cleanly with a partial report.
      "kill -INT $run; wait $run; echo run=$?";
  const Result r = run("sh -c '" + script + "'");
  std::cout << r.output;
  EXPECT_NE(r.output.find("list=0"), std::string::npos);
  EXPECT_NE(r.output.find("set=0"), std::string::npos);
  EXPECT_NE(r.output.find("bad=1"), std::string::npos);  // refused, with the reason
  EXPECT_NE(r.output.find("gain: expected a number"), std::string::npos);
  EXPECT_NE(r.output.find("activate=0"), std::string::npos);
  EXPECT_NE(r.output.find("run=130"), std::string::npos);  // interrupted on purpose, report written
  const auto list = read_json(dir + ".list.json");
  ASSERT_TRUE(list.is_array()) << list.dump();
  std::map<std::string, std::string> roles;
  for (const auto& c : list) roles[c["name"].get<std::string>()] = c["role"].get<std::string>();
  EXPECT_EQ(roles["leadlag"], "active");
  EXPECT_EQ(roles["sliding"], "shadow");

  // The plant started only when both controllers had matched: on the shadow
  // alone it would wait for an owner that is not there, and drop the rotor.
  EXPECT_NE(file_text(dir + "/plant_server.log").find("2 controller(s) matched"), std::string::npos);
  const auto s = read_json(dir + "/summary.json");
  ASSERT_EQ(s["takeovers"].size(), 1u) << s["takeovers"].dump();
  EXPECT_EQ(s["takeovers"][0]["to_id"], 2);
  EXPECT_FALSE(s["contact"].get<bool>());
  // The new gain took effect a few samples after the request reached the
  // controller (the re-design runs off the loop; figures printed).
  const auto leadlag = read_json(dir + "/controller_stats.json");
  const auto& set = leadlag["requests"][0];
  ASSERT_EQ(set["result"], "ok") << leadlag.dump();
  const double delay = leadlag["parameters_switched_at_seq"].get<double>() - set["received_at_seq"].get<double>();
  std::cout << "gain change: design " << set["design_us"] << " us, in effect " << delay << " samples after arrival\n";
  EXPECT_GE(delay, 0.0);
  EXPECT_LE(delay, 25.0);  // 5 ms: bounded by the control thread's scheduling here, not by the loop
  EXPECT_EQ(leadlag["requests"][1]["result"].get<std::string>().rfind("refused", 0), 0u);
}

TEST(SwapLoop, DdsSecurityKeepsAnUnauthorisedStrongerControllerOut) {
  // Lockstep, so the outcome depends on the permissions alone, not on timing.
  // On each DDS vendor, with the same CA, identities and permissions.
  for (const std::string vendor : {"fastdds", "cyclonedds"}) {
    const std::string sets = " --set mode=lockstep --set duration_s=1 --set transport=" + vendor;
    const auto secured = hilnet_run("bearing_rogue.yaml", run_dir("rogue_secured_" + vendor), sets);
    ASSERT_TRUE(secured.value("security", false)) << vendor;
    EXPECT_EQ(secured["transport"], vendor);
    EXPECT_EQ(secured["rogue_commands_applied"], 0) << vendor;
    EXPECT_EQ(secured["controllers_refused_by_security"], 1) << vendor;
    EXPECT_EQ(secured["applied_commands_by_controller"].value("1", 0), 5000) << vendor;  // the authorised one kept control
    EXPECT_FALSE(secured["contact"].get<bool>());
    // The same rogue without security: its strength of 100 wins.
    const auto open = hilnet_run("bearing_rogue.yaml", run_dir("rogue_open_" + vendor), sets + " --set security=off");
    EXPECT_FALSE(open.value("security", true));
    EXPECT_GT(open["rogue_commands_applied"].get<int>(), 0) << vendor;
    EXPECT_EQ(open["controllers_refused_by_security"], 0) << vendor;
  }
}
