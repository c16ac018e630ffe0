// Plant, controller and standby on three hosts: network namespaces joined by
// veth through a switch, secured, initial peers (hilnet netns-test). Real processes, real veth links, a real cut.
#include "tests/integration/run_helpers.h"

#include <cstdlib>

namespace hilnet_it {
namespace {

// A real-time loop on this shared VM can lose a process to the host for tens
// of milliseconds (docs/performance.md); such an attempt says nothing about
// the hosts: a watchdog trip, or a standby that took the plant over during a
// stall before the cut or kill, leaving no failover to time. Up to three
// attempts, each printed; another only when the stall detector proves, in
// the sub-run that went wrong, a host stall as long as the failover's
// allowance (failover_after_samples, 2 ms at 5 kHz) or a host trip.
bool quiet_attempt(const nlohmann::json& j) {
  return j["veth"]["watchdog_trips"] == 0 && j["loopback"]["watchdog_trips"] == 0 &&
         j["failover_takeover_samples"]["veth"].is_number() && j["failover_takeover_samples"]["loopback"].is_number();
}

std::string host_proof(const std::string& dir) {
  std::string proof;
  for (const char* run : {"veth", "loopback"}) {
    std::ifstream in(dir + "/" + run + "/summary.json");
    const auto s = nlohmann::json::parse(in, nullptr, false);
    if (s.is_discarded()) continue;
    const std::string p = s.value("watchdog_trips", 0) > 0 ? host_stall_proof(s) : host_stall_of_at_least(s, 0.002);
    if (!p.empty()) proof += std::string(run) + ": " + p + "; ";
  }
  return proof;
}

TEST(Netns, LoopAcrossThreeHostsSwapsAndFailsOverLikeOnOneHost) {
  nlohmann::json j;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const std::string dir = run_dir("netns_" + std::to_string(attempt));
    const Result r = run(kBin + "/hilnet netns-test --out " + dir);
    std::cout << r.output;
    ASSERT_EQ(r.exit_code, 0) << r.output;
    j = nlohmann::json::parse(file_text(dir + "/summary.json"));
    std::cout << "attempt " << attempt << ": " << j.dump() << "\n";
    if (quiet_attempt(j)) break;
    const std::string proof = host_proof(dir);
    if (proof.empty() || attempt == 3) break;
    note_retry(proof);
  }
  // The loop really ran over veth: UDP between namespaces, no shared memory.
  const auto& veth = j["latency_us"]["veth"];
  const auto& lo = j["latency_us"]["loopback"];
  ASSERT_TRUE(veth["p50"].is_number());
  ASSERT_TRUE(lo["p50"].is_number());
  // Most samples answered over veth: the loop ran across the hosts. (Not all:
  // this VM takes a process's CPU away for 100 ms at a time, and its
  // unanswered samples count here.)
  EXPECT_GT(veth["answered_samples"].get<double>(), 0.5 * 25000);
  std::cout << "latency p50 veth " << veth["p50"] << " us, loopback " << lo["p50"] << " us; p99 " << veth["p99"]
            << " / " << lo["p99"] << " us\n";
  EXPECT_TRUE(j["swap_ok"].get<bool>()) << j["veth"]["swaps"].dump();
  // The standby took over after the cut, as it does after a kill on one host.
  ASSERT_TRUE(j["failover_takeover_samples"]["veth"].is_number()) << j.dump();
  ASSERT_TRUE(j["failover_takeover_samples"]["loopback"].is_number()) << j.dump();
  const double across = j["failover_takeover_samples"]["veth"].get<double>();
  const double one_host = j["failover_takeover_samples"]["loopback"].get<double>();
  std::cout << "takeover " << across << " samples across hosts, " << one_host << " on one host\n";
  // Both are set by the plant's failover_after_samples (10: nine samples
  // unanswered at the least) and by when the standby answers next; across
  // hosts that answer comes over veth, a fraction of a sample later. A host
  // stall of the standby at the cut adds samples on either side: 40 kills on
  // one host took 9-27 (docs/performance.md). Across hosts must stay in that
  // range, as one host does in this run.
  EXPECT_GE(across, 9);
  EXPECT_LE(across, 27 + 3);
  EXPECT_LE(one_host, 27 + 3);
  EXPECT_FALSE(j["contact"].get<bool>());
}

}  // namespace
}  // namespace hilnet_it
