// The loop over a real SocketCAN bus: `hilnet can-vm` boots Debian's kernel
// under qemu with vcan0 and runs plant_server and controller_client over it
// (this machine's kernel has no AF_CAN). candump and canbusload record the
// bus in the guest; the host decodes the log per idl/hilnet_can.dbc.
#include "tests/integration/run_helpers.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using namespace hilnet_it;

bool vm_available(std::string* why) {
  if (run("command -v qemu-system-x86_64").exit_code != 0) {
    *why = "qemu-system-x86_64 is missing (./hilnet test installs qemu-system-x86)";
    return false;
  }
  if (run("ls /boot/vmlinuz-*").exit_code != 0) {
    *why = "no kernel in /boot (./hilnet test installs linux-image-amd64)";
    return false;
  }
  return true;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// Total bits of a canbusload log (its third column, summed over the intervals).
double canbusload_bits(const std::string& path) {
  std::ifstream in(path);
  double bits = 0.0;
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("vcan0@");
    if (at == std::string::npos) continue;
    std::istringstream ls(line.substr(at));
    std::string iface;
    double frames = 0, used = 0;
    ls >> iface >> frames >> used;
    bits += used;
  }
  return bits;
}

nlohmann::json can_log(const std::string& dir, const std::string& extra) {
  const Result r = run(kBin + "/hilnet can-log " + dir + "/candump.log --dbc " + std::string(HILNET_SOURCE_DIR) +
                       "/idl/hilnet_can.dbc --bitrate 1000000 " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return nlohmann::json::parse(r.output);
}

TEST(CanVm, BearingLockstepOverVcanEqualsInProcessAndItsFramesDecodePerTheDbc) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_lockstep");
  const Result r = run(std::string(HILNET_SOURCE_DIR) + "/hilnet can-vm " + kScenarios + "bearing_can.yaml --out " + dir);
  std::cout << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(dir + "/run/summary.json");
  EXPECT_EQ(s["transport"], "socketcan");
  EXPECT_EQ(s["mode"], "lockstep");
  EXPECT_EQ(s["samples"], 5000);
  EXPECT_EQ(s["deadline_misses"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["can_bus"]["corrupt_frames"], 0);
  // The accelerator the guest ran under: never KVM without a /dev/kvm.
  ASSERT_TRUE(s.contains("vm_accelerator")) << s.dump();
  EXPECT_TRUE(s["vm_accelerator"] == "kvm" || s["vm_accelerator"] == "tcg") << s["vm_accelerator"];
  if (!fs::exists("/dev/kvm")) {
    EXPECT_EQ(s["vm_accelerator"], "tcg");
    EXPECT_EQ(s["vm_accelerator_reason"], "no usable /dev/kvm");
  }
  EXPECT_NE(r.output.find("accelerator " + s["vm_accelerator"].get<std::string>()), std::string::npos) << r.output;

  // The same loop in process on this host: identical A/D counts, sample by sample.
  const std::string host = run_dir("can_vm_host");
  hilnet_run("bearing_can.yaml", host, "--set transport=fastdds --set mode=inprocess");
  const auto can_counts = csv_column(dir + "/run/samples.csv", "position_counts");
  ASSERT_EQ(can_counts.size(), 5000u);
  EXPECT_EQ(can_counts, csv_column(host + "/samples.csv", "position_counts")) << "position counts over CAN differ from the in-process run";

  // candump in the guest saw every frame; each decodes per the DBC with a good CRC.
  const auto log = can_log(dir, "");
  EXPECT_EQ(log["messages"]["bearing_measurement"], 5000);
  EXPECT_EQ(log["messages"]["bearing_command_node1"], 5000);
  EXPECT_EQ(log["crc_errors"], 0);
  EXPECT_EQ(log["unknown_ids"], 0);
  // canbusload (worst case, and -e exact) counts the same bits for the same traffic.
  EXPECT_DOUBLE_EQ(log["bits"].get<double>(), canbusload_bits(dir + "/canbusload.log"));
  EXPECT_DOUBLE_EQ(can_log(dir, "--exact")["bits"].get<double>(), canbusload_bits(dir + "/canbusload_exact.log"));
  // The plant's own bus model: 5000 x (95 + 125) bit at 1 Mbit/s for the
  // samples, plus the hand-shake (descriptor and hello frames, as many as the
  // controller took to join: 14 descriptors, 2 ms, once in CI). candump saw
  // the same traffic, and a few hand-shake frames from before the plant's
  // model started counting (126-127 bit each).
  const double busy_s = s["can_bus"]["busy_s"].get<double>();
  EXPECT_GE(busy_s, 5000 * 220e-6);
  EXPECT_LT(busy_s - 5000 * 220e-6, 0.01);
  EXPECT_NEAR(busy_s, log["bits"].get<double>() / 1e6, 10 * 127e-6);
}

}  // namespace
