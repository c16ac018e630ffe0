// The swap audit: which scheduled swaps the plant's takeover log shows, and
// the host profiles for plant and controllers on separate hosts.
#include "analysis/swap_audit.h"
#include "transport/fastdds/dds_profile.h"

#include <gtest/gtest.h>

namespace hilnet {
namespace {

Scenario two_controllers_swapping_at(std::initializer_list<double> at_s) {
  Scenario s;
  s.sample_rate_hz = 5000;
  ControllerSlot a, b;
  a.name = "a";
  a.settings.controller_id = 1;
  b.name = "b";
  b.settings.controller_id = 2;
  s.controllers = {a, b};
  bool to_b = true;
  for (double t : at_s) {
    ControlRequest r;
    r.target = to_b ? "b" : "a";
    r.at_seq = static_cast<uint64_t>(t * s.sample_rate_hz);
    s.swaps.push_back(r);
    to_b = !to_b;
  }
  return s;
}

nlohmann::json takeover(double t_s, int from, int to) {
  return {{"t_s", t_s}, {"from_id", from}, {"to_id", to}, {"samples", 0}};
}

TEST(SwapAudit, EverySwapSeenInTheTakeoversIsHonouredAndTheRestMissed) {
  // Swaps: to b at 1 s, to a at 2 s, to b at 3 s. The log: swap 1 at once, a
  // failover to a and its hand-back to b at 1.5 s, nothing at 2 s, and a
  // takeover by a at 3.04 s.
  const Scenario s = two_controllers_swapping_at({1.0, 2.0, 3.0});
  const nlohmann::json t = nlohmann::json::array(
      {takeover(1.0002, 1, 2), takeover(1.5, 2, 1), takeover(1.5004, 1, 2), takeover(3.04, 2, 1)});
  const nlohmann::json a = swap_audit(s, t, -1.0);
  EXPECT_EQ(a["scheduled"], 3);
  EXPECT_EQ(a["list"][0]["honoured"], true);
  EXPECT_NEAR(a["list"][0]["handover_delay_s"].get<double>(), 0.0002, 1e-9);
  EXPECT_EQ(a["list"][1]["honoured"], false);  // b kept the plant
  // Swap 3 targets b, which owns the plant since 1.5004 s but loses it to a
  // within the window: not honoured.
  EXPECT_EQ(a["list"][2]["honoured"], false);
  EXPECT_EQ(a["honoured"], 1);
  EXPECT_EQ(a["missed"], 2);
  EXPECT_EQ(a["other_takeovers"], 3);
  // Without the takeover at 3.04 s, b holds the plant through the window.
  nlohmann::json kept = t;
  kept.erase(3);
  const nlohmann::json k = swap_audit(s, kept, -1.0);
  EXPECT_EQ(k["list"][2]["honoured"], true);
  EXPECT_DOUBLE_EQ(k["list"][2]["handover_delay_s"].get<double>(), 0.0);
}

TEST(SwapAudit, NoSwapIsHonouredOnceThePlantIsSafe) {
  const Scenario s = two_controllers_swapping_at({1.0, 2.0});
  const nlohmann::json t = nlohmann::json::array({takeover(1.0002, 1, 2)});
  const nlohmann::json a = swap_audit(s, t, 1.5);  // watchdog at 1.5 s
  EXPECT_EQ(a["list"][0]["honoured"], true);
  EXPECT_EQ(a["list"][1]["honoured"], false);
  EXPECT_EQ(a["missed"], 1);
}

TEST(SwapAudit, TheTakeoverAfterAFaultIsTheFirstAwayFromTheFaultyController) {
  nlohmann::json after_kill = takeover(3.0021, 1, 2);
  after_kill["samples"] = 11;
  const nlohmann::json t = nlohmann::json::array({takeover(0.5, 1, 2), takeover(0.6, 2, 1), after_kill});
  EXPECT_EQ(takeover_after_fault(t, 1, 3.0), 11u);
  EXPECT_EQ(takeover_after_fault(t, 1, 3.5), std::nullopt);
}

TEST(HostProfile, BindsTheHostsAddressOnlyAndNamesTheDiscoveryServer) {
  HostProfile p;
  p.address = "10.77.0.2";
  p.server_address = "10.77.0.1";
  const std::string x = host_profile_xml(p);
  EXPECT_NE(x.find("<interfaceWhiteList><address>10.77.0.2</address></interfaceWhiteList>"), std::string::npos);
  EXPECT_NE(x.find("<discoveryProtocol>CLIENT</discoveryProtocol>"), std::string::npos);
  EXPECT_NE(x.find("<address>10.77.0.1</address><port>11811</port>"), std::string::npos);
  EXPECT_EQ(x.find("SHM"), std::string::npos);          // no shared memory between hosts
  EXPECT_EQ(x.find("127.0.0.1"), std::string::npos);    // nor loopback
  p.discovery = "initial_peers";
  p.peers = {"10.77.0.1", "10.77.0.3"};
  const std::string y = host_profile_xml(p);
  EXPECT_NE(y.find("<initialPeersList><locator><udpv4><address>10.77.0.1</address></udpv4></locator>"), std::string::npos);
  EXPECT_EQ(y.find("discoveryProtocol"), std::string::npos);
}

TEST(HostProfile, RefusesWhatIsNotAnAddress) {
  HostProfile p;
  p.address = "10.77.0";
  p.server_address = "10.77.0.1";
  try {
    host_profile_xml(p);
    FAIL() << "accepted 10.77.0";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "address: '10.77.0' is not an IPv4 address");
  }
  p.address = "10.77.0.2";
  p.discovery = "multicast";
  EXPECT_THROW(host_profile_xml(p), std::invalid_argument);
}

}  // namespace
}  // namespace hilnet
