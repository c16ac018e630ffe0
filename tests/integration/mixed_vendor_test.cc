// One loop, two DDS vendors: Fast DDS and Cyclone DDS speak RTPS to each
// other, so the plant and each controller may run on either. Lockstep is
// deterministic, so a vendor that carries the loop faithfully leaves the
// samples exactly as the other does.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>

using namespace hilnet_it;

TEST(MixedVendors, LockstepIsTheSameLoopWhicheverVendorCarriesEachSide) {
  const std::string fast = run_dir("vendors_fast"), cyclone = run_dir("vendors_cyclone"),
                    fast_plant = run_dir("vendors_fast_plant"), cyclone_plant = run_dir("vendors_cyclone_plant");
  const auto sf = hilnet_run("bearing_step_lockstep.yaml", fast);
  const auto sc = hilnet_run("bearing_step_lockstep.yaml", cyclone, "--set transport=cyclonedds");
  hilnet_run("bearing_step_lockstep.yaml", fast_plant, "--set controller_client.transport=cyclonedds");
  hilnet_run("bearing_step_lockstep.yaml", cyclone_plant,
             "--set transport=cyclonedds --set controller_client.transport=fastdds");
  ASSERT_EQ(sf["transport"], "fastdds");
  ASSERT_EQ(sc["transport"], "cyclonedds");
  const std::string csv = file_text(fast + "/samples.csv");
  ASSERT_GT(csv.size(), 1000000u);
  EXPECT_TRUE(csv == file_text(cyclone + "/samples.csv")) << "Cyclone DDS differs from Fast DDS";
  EXPECT_TRUE(csv == file_text(fast_plant + "/samples.csv")) << "plant on Fast DDS, controller on Cyclone differs";
  EXPECT_TRUE(csv == file_text(cyclone_plant + "/samples.csv")) << "plant on Cyclone, controller on Fast DDS differs";
  EXPECT_EQ(sc["deadline_misses"], 0);
  EXPECT_EQ(sc["shm_leftovers"], 0);
}

TEST(MixedVendors, RealTimeLoopClosesAcrossVendorsEitherWayRound) {
  for (const std::string sets : {"--set controller_client.transport=cyclonedds",
                                 "--set transport=cyclonedds --set controller_client.transport=fastdds"}) {
    const auto s = realtime_run_without_host_stall("bearing_step.yaml", "vendors_realtime", sets);
    EXPECT_EQ(s["watchdog_trips"], 0) << sets;
    EXPECT_FALSE(s["contact"].get<bool>()) << sets;
    // Every sample answered in time but a few: the commands came back over the other vendor.
    EXPECT_LT(s["deadline_miss_rate"].get<double>(), 0.2) << sets;
    EXPECT_FALSE(s["metrics"]["settling_time_s"].is_null()) << sets;
  }
}

TEST(MixedVendors, ALiveSwapHandsAFastDdsControllersLoopToACycloneOne) {
  // bearing_swap_run.yaml: lead-lag (3.12) to sliding (5.27) at 0.5 s in
  // lockstep; here the sliding controller's process is on Cyclone DDS.
  const std::string same = run_dir("swap_one_vendor"), mixed = run_dir("swap_two_vendors");
  hilnet_run("bearing_swap_run.yaml", same);
  const auto s = hilnet_run("bearing_swap_run.yaml", mixed, "--set extra_controllers.0.transport=cyclonedds");
  ASSERT_EQ(s["takeovers"].size(), 1u) << s["takeovers"].dump();
  EXPECT_EQ(s["takeovers"][0]["from_id"], 1);
  EXPECT_EQ(s["takeovers"][0]["to_id"], 2);
  EXPECT_EQ(s["takeovers"][0]["samples"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_TRUE(file_text(same + "/samples.csv") == file_text(mixed + "/samples.csv"))
      << "the swap across vendors differs from the swap on one";
}
