// Cyclone DDS over iceoryx shared memory (dds.data_sharing: true over
// transport: cyclonedds): the periodic topics leave the network, the loop is
// the same loop, and the run's broker (iox-roudi) is started and stopped by
// the run itself, leaving nothing behind even when a controller is killed.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

using namespace hilnet_it;

namespace {

const std::string kCycloneShm = " --set transport=cyclonedds --set dds.data_sharing=";

// Runs `hilnet run` in a network namespace of its own and returns the UDP
// datagrams sent in it (/proc/net/snmp, Udp OutDatagrams).
long udp_datagrams_of_run(const std::string& scenario, const std::string& dir, const std::string& sets) {
  const std::string script = dir + ".sh";
  std::ofstream(script) << "ip link set lo up\n"
                        << "sent() { awk '/^Udp:/ {n++} /^Udp:/ && n == 2 {print $5}' /proc/net/snmp; }\n"
                        << "a=$(sent)\n"
                        << kBin << "/hilnet run " << kScenarios << scenario << " --out " << dir << " --quiet " << sets
                        << " > " << dir << ".log 2>&1 || exit 1\n"
                        << "echo $(($(sent) - a))\n";
  const Result r = run("unshare -n sh " + script);
  EXPECT_EQ(r.exit_code, 0) << r.output << file_text(dir + ".log");
  return std::atol(r.output.c_str());
}

std::set<std::string> entries(const std::string& dir, const std::string& prefix) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.insert(name);
  }
  return out;
}

bool broker_running() { return run("pgrep -x iox-roudi").exit_code == 0; }

}  // namespace

TEST(CycloneOverIceoryx, ThePeriodicTopicsLeaveTheNetworkAndLockstepIsTheSameLoop) {
  // 1 s of lockstep: 5000 measurements and 5000 commands. Over UDP each is a
  // datagram (the counterpart, showing the count sees them); over iceoryx
  // only discovery and heartbeats remain.
  const std::string udp = run_dir("iceoryx_off"), shm = run_dir("iceoryx_on");
  fs::create_directories(fs::path(udp).parent_path());
  const std::string sets = " --set duration_s=1 --outputs csv" + kCycloneShm;
  const long over_udp = udp_datagrams_of_run("bearing_step_lockstep.yaml", udp, sets + "false");
  const long over_shm = udp_datagrams_of_run("bearing_step_lockstep.yaml", shm, sets + "true");
  std::cout << "UDP datagrams in 1 s of lockstep: " << over_udp << " over UDP, " << over_shm << " over iceoryx\n";
  EXPECT_GE(over_udp, 10000);
  EXPECT_LT(over_shm, 1000);
  const std::string csv = file_text(udp + "/samples.csv");
  ASSERT_GT(csv.size(), 100000u);
  EXPECT_TRUE(csv == file_text(shm + "/samples.csv")) << "the loop over iceoryx differs from the loop over UDP";
  EXPECT_FALSE(broker_running());
}

TEST(CycloneOverIceoryx, AKilledControllerLeavesThePlantSafeAndNoBrokerOrSharedMemoryBehind) {
  const auto shm_before = entries("/dev/shm", ""), clients_before = entries("/tmp", "iceoryx_rt_");
  // Killed at 1.0 s, as in BearingLoop's kill test: after the 0.5 s step has
  // settled. Killed at the step's own instant, one fresh-clone run ended on a
  // pole face (overshoot 916 %) before the watchdog's 20 ms were up.
  const auto s = hilnet_run("bearing_step.yaml", run_dir("iceoryx_kill"),
                            "--set duration_s=2 --set faults.kill_controller_at_s=1.0" + kCycloneShm + "true");
  EXPECT_EQ(s["watchdog_trips"], 1);  // the plant held its coils off once the commands stopped
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["shm_leftovers"], 0);
  EXPECT_FALSE(broker_running());
  EXPECT_EQ(entries("/dev/shm", ""), shm_before);
  // The killed controller never deregistered from iceoryx: its socket in /tmp
  // is removed by the run (which may remove older leftovers too).
  for (const auto& e : entries("/tmp", "iceoryx_rt_")) EXPECT_TRUE(clients_before.count(e) == 1) << "left behind: " << e;
}

TEST(CycloneOverIceoryx, ARunWaitsWhileAnotherHoldsTheBrokerAndThenCompletes) {
  // iceoryx 2.0 has one broker per machine: a run queues behind the one that
  // holds it. Here the test holds the run's lock for 2 s, as another run would.
  const std::string dir = run_dir("iceoryx_second");
  fs::create_directories(fs::path(dir).parent_path());
  const std::string held = dir + ".held";
  const std::string cmd = kBin + "/hilnet run " + kScenarios + "bearing_step_lockstep.yaml --set duration_s=0.5" +
                          kCycloneShm + "true --outputs summary --out " + dir;
  const Result r = run("flock /tmp/hilnet-iceoryx.lock sh -c 'touch " + held + "; sleep 2' & while [ ! -e " + held +
                       " ]; do sleep 0.05; done; " + cmd + " > " + dir + ".log 2>&1; echo rc=$?; wait");
  EXPECT_NE(r.output.find("rc=0"), std::string::npos) << r.output << file_text(dir + ".log");
  const std::string log = file_text(dir + ".log");
  EXPECT_NE(log.find("waiting for another run's iceoryx broker"), std::string::npos) << log;
  EXPECT_FALSE(broker_running());
}
