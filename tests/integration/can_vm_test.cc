// The loop over a real SocketCAN bus: `hilnet can-vm` boots Debian's kernel
// under qemu with vcan0 and runs plant_server and controller_client over it
// (this machine's kernel has no AF_CAN). candump and canbusload record the
// bus in the guest; the host decodes the log per idl/hilnet_can.dbc.
#include "tests/integration/run_helpers.h"
#include "transport/socketcan/can_bus_timing.h"

#include <algorithm>
#include <map>
#include <set>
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

// One decoded frame of hilnet can-log --csv: its time, its message, whether its CRC held, its signals.
struct DecodedFrame {
  double t_s = 0.0;  // candump's timestamp
  std::string message;
  bool crc_ok = false;
  std::map<std::string, double> signals;
};

std::vector<DecodedFrame> decoded_frames(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::vector<DecodedFrame> out;
  std::string line;
  std::getline(in, line);  // t_s,id,message,crc_ok,signals
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string t, id, crc, signals;
    DecodedFrame f;
    std::getline(ls, t, ',');
    std::getline(ls, id, ',');
    std::getline(ls, f.message, ',');
    std::getline(ls, crc, ',');
    std::getline(ls, signals);
    f.t_s = std::stod(t);
    f.crc_ok = crc == "1";
    std::stringstream ss(signals);
    for (std::string kv; std::getline(ss, kv, ';');) {
      const auto eq = kv.find('=');
      if (eq != std::string::npos) f.signals[kv.substr(0, eq)] = std::stod(kv.substr(eq + 1));
    }
    out.push_back(f);
  }
  return out;
}

// The commands the plant applied (samples.csv: one a sample), against the
// command frames node 1 put on the bus (candump, decoded), in D/A codes.
struct AppliedAgainstSent {
  std::size_t applied = 0;                // samples with a command
  std::size_t from_good_frames = 0;       // whose codes a frame with a good CRC carried
  std::size_t only_from_corrupted = 0;    // whose codes only a corrupted frame carried
  std::size_t distinct_corrupted = 0;     // corrupted command frames' distinct codes
  std::size_t corrupted_only_values = 0;  // ... that no good frame carried
  std::string first_not_from_good;
};

AppliedAgainstSent applied_against_sent(const std::string& dir, const std::vector<DecodedFrame>& frames) {
  const double code_a = 0.0006201171875;  // one D/A code of the coil current
  std::set<std::pair<long, long>> sent_good, sent_bad;
  for (const DecodedFrame& f : frames) {
    if (f.message != "bearing_command_node1") continue;
    const std::pair<long, long> codes{std::lround(f.signals.at("coil1_current") / code_a), std::lround(f.signals.at("coil2_current") / code_a)};
    (f.crc_ok ? sent_good : sent_bad).insert(codes);
  }
  AppliedAgainstSent a;
  a.distinct_corrupted = sent_bad.size();
  for (const auto& codes : sent_bad) a.corrupted_only_values += sent_good.count(codes) == 0 ? 1 : 0;
  const auto c1 = csv_column(dir + "/run/samples.csv", "coil1_current_commanded_a");
  const auto c2 = csv_column(dir + "/run/samples.csv", "coil2_current_commanded_a");
  for (std::size_t k = 0; k < c1.size() && k < c2.size(); ++k) {
    if (c1[k].empty()) continue;  // nothing commanded yet
    const std::pair<long, long> codes{std::lround(std::stod(c1[k]) / code_a), std::lround(std::stod(c2[k]) / code_a)};
    ++a.applied;
    if (sent_good.count(codes) != 0) {
      ++a.from_good_frames;
      continue;
    }
    if (sent_bad.count(codes) != 0) ++a.only_from_corrupted;
    if (a.first_not_from_good.empty()) {
      a.first_not_from_good = "sample " + std::to_string(k) + " applied codes " + std::to_string(codes.first) + ", " +
                              std::to_string(codes.second) + ", which no frame with a good CRC carried";
    }
  }
  return a;
}

nlohmann::json can_log_of(const std::string& log_path, const std::string& extra) {
  const Result r = run(kBin + "/hilnet can-log " + log_path + " --dbc " + std::string(HILNET_SOURCE_DIR) +
                       "/idl/hilnet_can.dbc --bitrate 1000000 " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return nlohmann::json::parse(r.output);
}

nlohmann::json can_log(const std::string& dir, const std::string& extra) { return can_log_of(dir + "/candump.log", extra); }

// The lines of candump.log from the first that contains `from` to the last
// that contains `to`, written to `path`.
void write_log_span(const std::string& dir, const std::string& from, const std::string& to, const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(dir + "/candump.log");
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::size_t first = 0, last = lines.size();
  while (first < lines.size() && lines[first].find(from) == std::string::npos) ++first;
  while (last > first && lines[last - 1].find(to) == std::string::npos) --last;
  std::ofstream out(path);
  for (std::size_t k = first; k < last; ++k) out << lines[k] << "\n";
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
  const auto log = can_log(dir, "--csv " + dir + "/decoded.csv");
  EXPECT_EQ(log["messages"]["bearing_measurement"], 5000);
  // Sample by sample, the position the DBC decodes from each measurement
  // frame is the run's own A/D reading (seq restored from its low byte).
  std::vector<long> on_the_wire;
  for (const DecodedFrame& f : decoded_frames(dir + "/decoded.csv")) {
    if (f.message != "bearing_measurement") continue;
    ASSERT_TRUE(f.crc_ok);
    const long seq = static_cast<long>(f.signals.at("seq"));
    ASSERT_EQ(seq, static_cast<long>(on_the_wire.size() % 256)) << "frame " << on_the_wire.size();
    on_the_wire.push_back(std::lround(f.signals.at("position") / 7.75148034671e-09));  // the DBC's factor: one A/D count
  }
  ASSERT_EQ(on_the_wire.size(), can_counts.size());
  for (std::size_t k = 0; k < on_the_wire.size(); ++k) {
    ASSERT_EQ(on_the_wire[k], std::stol(can_counts[k])) << "sample " << k;
  }
  EXPECT_EQ(log["messages"]["bearing_command_node1"], 5000);
  EXPECT_EQ(log["crc_errors"], 0);
  EXPECT_EQ(log["unknown_ids"], 0);
  // canbusload (worst case, and -e exact) counts the same bits for the same traffic.
  EXPECT_DOUBLE_EQ(log["bits"].get<double>(), canbusload_bits(dir + "/canbusload.log"));
  EXPECT_DOUBLE_EQ(can_log(dir, "--exact")["bits"].get<double>(), canbusload_bits(dir + "/canbusload_exact.log"));
  // The plant's own bus model: 5000 x (95 + 125) bit at 1 Mbit/s for the
  // samples, plus the hand-shake (descriptors, hellos, heartbeats, as many as
  // the controller took to join: 14 descriptors, 2 ms, once in CI).
  const double busy_s = s["can_bus"]["busy_s"].get<double>();
  const uint64_t modelled_frames = s["can_bus"]["frames"].get<uint64_t>();
  EXPECT_GE(busy_s, 5000 * 220e-6);
  EXPECT_LT(busy_s - 5000 * 220e-6, 0.01);
  // The model counts what the plant's socket heard until the last command it
  // waited for: candump's frames up to that command, without the controller's
  // heartbeats after it (the plant had stopped reading). Hellos sent before the
  // plant's socket opened are on candump's log only: the model's count lies
  // between the log from the plant's first frame (a descriptor, 0x101) and the
  // whole log, both up to the last command (0x121). Bits counted the same way
  // (worst-case stuffing), so the bounds are exact.
  write_log_span(dir, "vcan0 101#", "vcan0 121#", dir + "/from_plant_start.log");
  write_log_span(dir, "vcan0 ", "vcan0 121#", dir + "/to_last_command.log");
  const auto least = can_log_of(dir + "/from_plant_start.log", ""), most = can_log_of(dir + "/to_last_command.log", "");
  std::cout << "bus model " << modelled_frames << " frames, " << busy_s << " s; candump from the plant's first frame " << least["frames"]
            << " frames, " << least["bits"] << " bit; up to the last command " << most["frames"] << ", " << most["bits"] << " bit\n";
  EXPECT_GE(modelled_frames, least["frames"].get<uint64_t>());
  EXPECT_LE(modelled_frames, most["frames"].get<uint64_t>());
  EXPECT_GE(busy_s, least["bits"].get<double>() / 1e6 - 1e-9);
  EXPECT_LE(busy_s, most["bits"].get<double>() / 1e6 + 1e-9);
}

// What every real-time run over the bus in the VM must show: it ran where it
// says, at the rate it ships, settled, off the faces and within the miss rate.
// Samples whose measurement or command a fault destroyed on the bus are
// misses by construction; the bound is on the others, the loop's timing.
void expect_settled_real_time(const nlohmann::json& s, double max_miss_rate, uint64_t lost_to_faults = 0) {
  EXPECT_EQ(s["transport"], "socketcan");
  EXPECT_EQ(s["mode"], "realtime");
  ASSERT_TRUE(s.contains("vm_accelerator")) << s.dump();
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  const uint64_t misses = s["deadline_misses"].get<uint64_t>(), samples = s["samples"].get<uint64_t>();
  ASSERT_GE(misses, lost_to_faults);
  EXPECT_LT(static_cast<double>(misses - lost_to_faults) / static_cast<double>(samples), max_miss_rate)
      << misses << " misses, " << lost_to_faults << " of them samples a fault destroyed";
  ASSERT_FALSE(s["metrics"]["settling_time_s"].is_null()) << s["metrics"].dump();
  EXPECT_LT(std::fabs(s["metrics"]["steady_state_error_m"].get<double>()), 0.5e-6);
}

// Two laws and the plant on the guest's two vCPUs: the miss rate follows the
// host's speed (0.75-8 % in runs here, 16-19 % in one CI run, with the same
// code). These tests are about hand-overs; the bound only catches a loop that
// no longer closes (every sample missed, as before the bus model's clock fix).
constexpr double kTwoNodeMissBound = 0.5;

nlohmann::json can_vm_run(const std::string& scenario, const std::string& dir, const std::string& sets = "") {
  const Result r = run(std::string(HILNET_SOURCE_DIR) + "/hilnet can-vm " + kScenarios + scenario + " " + sets + " --out " + dir);
  std::cout << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_json(dir + "/run/summary.json");
}

// The loop in real time on a real kernel's SocketCAN, at the rate the
// scenario ships (the fastest under 5 % misses in this guest: docs/performance.md).
TEST(CanVm, BearingInRealTimeOverVcanSettlesAtTheRateItShips) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_realtime");
  const auto s = can_vm_run("bearing_can_realtime.yaml", dir);
  EXPECT_EQ(s["sample_rate_hz"], 1000.0);
  EXPECT_EQ(s["samples"], 2000);
  expect_settled_real_time(s, 0.05);
  std::cout << "over vcan at " << s["sample_rate_hz"] << " Hz under " << s["vm_accelerator"] << ": latency p50 "
            << s["latency_us"]["p50"] << " us, p99 " << s["latency_us"]["p99"] << " us, misses " << s["deadline_miss_rate"] << "\n";
}

// The stepper in real time over the bus at 1 kHz, the rate it closes at in
// this guest (at its 2 kHz half the samples miss): the run completes and the
// loop closes. Whether the 10 nm spec holds depends on the host's stalls
// during the moves (3.7-7.1 nm in four of seven runs, 17.6-27.2 nm in the
// first window of the other three; beside another job the fine stage left
// its travel twice: docs/results.md), so it is printed, as over DDS
// (StepperLoop.*).
TEST(CanVm, StepperInRealTimeOverVcanClosesAtOneKilohertz) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_stepper");
  const auto s = can_vm_run("stepper_can_realtime.yaml", dir);
  EXPECT_EQ(s["transport"], "socketcan");
  EXPECT_EQ(s["mode"], "realtime");
  EXPECT_EQ(s["sample_rate_hz"], 1000.0);
  EXPECT_EQ(s["samples"], 2400);
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_LT(s["deadline_miss_rate"].get<double>(), kTwoNodeMissBound);
  ASSERT_EQ(s["metrics"]["exposure_rms_per_window_m"].size(), 2u);
  // The control outcome that holds whatever the guest's host does: y1 inside
  // its limit. The exposure windows are not bounded: the guest has no stall
  // detector to prove a spoiled window the host's, and fresh-clone suites
  // saw 6.8 and 784 nm in one run (27.2 nm the worst of seven before). The
  // forces are not bounded either: at 1 kHz, with the bus's latency, F1
  // reaches its 200 N limit for a few milliseconds of a move, and the
  // actuator clamps it, as the hardware's would.
  const auto& m = s["metrics"];
  EXPECT_LT(m["max_abs_y1_m"].get<double>(), m["y1_limit_m"].get<double>());
  EXPECT_FALSE(s["y1_limit_breached"].get<bool>());
  std::cout << "stepper over vcan at 1 kHz under " << s["vm_accelerator"] << ": exposure RMS "
            << s["metrics"]["exposure_rms_m"].get<double>() * 1e9 << " nm, max |y1| " << s["metrics"]["max_abs_y1_m"].get<double>() * 1e6
            << " um, latency p50 " << s["latency_us"]["p50"] << " us, misses " << s["deadline_miss_rate"] << ", spec "
            << (s["metrics"]["spec_met"].get<bool>() ? "met" : "not met") << "\n";
}

// Two controller nodes on vcan0: the scheduled swap hands over at its sample
// (the plant's takeover from node 1 to node 2), without a bump.
TEST(CanVm, TwoNodesSwapAtTheScheduledSampleBumpless) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_swap");
  const auto s = can_vm_run("bearing_can_swap.yaml", dir);
  expect_settled_real_time(s, kTwoNodeMissBound);
  ASSERT_EQ(s["swaps"]["honoured"], 1) << s["swaps"].dump();
  const auto& swap = s["swaps"]["list"][0];
  EXPECT_DOUBLE_EQ(swap["at_s"].get<double>(), 1.2);
  EXPECT_LT(swap["handover_delay_s"].get<double>(), 0.005);
  // Both nodes heard: each sent a command every sample it saw, and heartbeats.
  for (const char* node : {"leadlag_a", "leadlag_b"}) {
    EXPECT_GT(s["can_bus"]["nodes"][node]["commands"].get<uint64_t>(), 1500u) << node;
    EXPECT_GT(s["can_bus"]["nodes"][node]["heartbeats"].get<uint64_t>(), 5u) << node;
  }
  // Bumpless: across the hand-over the currents step no more than they did
  // sample to sample before it, and the error stays within 0.5 um of what it was.
  const auto& bump = swap["bump"];
  std::cout << "bump " << bump.dump() << "\n";
  EXPECT_LE(bump["command_step_at_handover"].get<double>(), bump["command_step_max_before"].get<double>() + 1e-9);
  EXPECT_LT(bump["error_peak_after"].get<double>(), bump["error_peak_before"].get<double>() + 0.5e-6);
}

// The active node's process is killed: its commands stop and, after
// safety.failover_after_samples, the plant takes the standby's; the standby
// steers (told by the plant's status frame) and the bearing stays off its faces.
TEST(CanVm, KillingTheActiveNodeHandsThePlantToTheStandby) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_failover");
  const auto s = can_vm_run("bearing_can_failover.yaml", dir);
  expect_settled_real_time(s, kTwoNodeMissBound);
  ASSERT_FALSE(s["failover_takeover_samples"].is_null()) << s["takeovers"].dump();
  const uint64_t samples = s["failover_takeover_samples"].get<uint64_t>();
  EXPECT_GE(samples, 19u);  // failover_after_samples: 20 (the owner's last sample not counted)
  EXPECT_LE(samples, 25u);
  const auto standby = read_json(dir + "/run/controller_stats_leadlag_b.json");
  EXPECT_GE(standby["takeovers"].get<uint64_t>(), 1u);
  EXPECT_EQ(standby["final_role"], "active");  // a steering standby shows as active
}

// 1 % of the frames each node sends corrupted on the bus (one bit flipped
// after the CRC): every one is rejected by its receiver's CRC and counted,
// the counts match frame for frame, no corrupted command is applied, and the
// loop stays settled.
TEST(CanVm, OnePercentCorruptedFramesAreRejectedByTheirCrcAndTheLoopHolds) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_corrupt");
  const auto s = can_vm_run("bearing_can_realtime.yaml", dir, "--set can.faults.corrupt_rate=0.01 --set can.faults.seed=7");
  const auto log = can_log(dir, "--csv " + dir + "/decoded.csv");
  const auto frames = decoded_frames(dir + "/decoded.csv");
  const auto latency_us = csv_column(dir + "/run/samples.csv", "latency_us");
  // The n-th measurement frame is sample n's. A sample whose measurement was
  // corrupted gets no command (its latency is empty); one whose command was
  // corrupted gets none the plant accepts.
  std::size_t measurement = 0, corrupted_commands = 0;
  std::vector<std::size_t> corrupted_measurements;
  for (const DecodedFrame& f : frames) {
    if (f.message == "bearing_measurement" && !f.crc_ok) corrupted_measurements.push_back(measurement);
    if (f.message == "bearing_measurement") ++measurement;
    if (f.message == "bearing_command_node1" && !f.crc_ok) ++corrupted_commands;
  }
  ASSERT_EQ(measurement, latency_us.size());
  for (const std::size_t k : corrupted_measurements) EXPECT_EQ(latency_us[k], "") << "sample " << k << " was answered, its measurement corrupted";
  const std::size_t unanswered = static_cast<std::size_t>(std::count(latency_us.begin(), latency_us.end(), ""));
  EXPECT_GE(unanswered, corrupted_measurements.size() + corrupted_commands);
  std::cout << "samples lost to corruption: " << corrupted_measurements.size() << " measurements, " << corrupted_commands
            << " commands; unanswered samples " << unanswered << "\n";
  expect_settled_real_time(s, 0.05, corrupted_measurements.size() + corrupted_commands);
  const auto plant = read_json(dir + "/run/plant_stats.json")["can_bus"];
  const auto controller = read_json(dir + "/run/controller_stats.json")["can_bus"];
  const uint64_t plant_sent_bad = plant["injected"]["corruptions"], controller_sent_bad = controller["injected"]["corruptions"];
  std::cout << "corrupted: by the plant " << plant_sent_bad << ", by the controller " << controller_sent_bad << "\n";
  // About 1 % of some 4000 frames: 2000 measurements, 2000 commands.
  EXPECT_GT(plant_sent_bad + controller_sent_bad, 15u);
  EXPECT_LT(plant_sent_bad + controller_sent_bad, 80u);
  EXPECT_EQ(plant["corrupt_frames"], controller_sent_bad);
  EXPECT_EQ(controller["corrupt_frames"], plant_sent_bad);
  EXPECT_EQ(log["crc_errors"].get<uint64_t>(), plant_sent_bad + controller_sent_bad);  // candump saw them on the bus
  // Every command the plant applied is one a frame with a good CRC carried.
  const AppliedAgainstSent a = applied_against_sent(dir, frames);
  EXPECT_GT(a.applied, 1900u);
  EXPECT_EQ(a.from_good_frames, a.applied) << a.first_not_from_good;
  std::cout << "corrupted commands: " << a.distinct_corrupted << " distinct, " << a.corrupted_only_values
            << " with values no good frame carried; applied " << a.applied << ", none of them\n";
}

// The counterpart: the same faults with the plant's command CRC check off
// (can.check_command_crc: false). Corrupted commands reach the coils: the
// plant applies values that only a corrupted frame carried.
TEST(CanVm, WithoutItsCrcCheckThePlantAppliesCorruptedCommands) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_corrupt_unchecked");
  can_vm_run("bearing_can_realtime.yaml", dir,
             "--set can.faults.corrupt_rate=0.01 --set can.faults.seed=7 --set can.check_command_crc=false");
  can_log(dir, "--csv " + dir + "/decoded.csv");
  const AppliedAgainstSent a = applied_against_sent(dir, decoded_frames(dir + "/decoded.csv"));
  std::cout << "CRC check off: " << a.corrupted_only_values << " corrupted commands with values no good frame carried; "
            << a.only_from_corrupted << " of " << a.applied << " applied commands were theirs\n";
  EXPECT_GT(a.corrupted_only_values, 0u);
  EXPECT_GT(a.only_from_corrupted, 0u);
}

// hilnet control on the bus: its management frame activates the named node
// (the run's scenario says which node it is), whose heartbeat then shows it
// active and whose commands the plant takes from then on. Asserted is the
// chain on the bus, not its time: starting hilnet control in the guest (3 s
// of the CPU under software emulation) takes from the loops what they need,
// runs here went from 3 % misses to 42 % and onto a face while it started,
// and node 2's control thread, an ordinary thread, took 2.9-22 ms from the
// frame to raising its strength (median 7.5 ms, 19 runs; a CI run's 20 ms
// failed the bound this test had). The test prints that delay.
TEST(CanVm, AManagementFrameFromHilnetControlHandsOverToTheNamedNode) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_control");
  // The controllers as ordinary threads, the plant's loop alone under
  // SCHED_FIFO: beside controllers spinning under SCHED_FIFO, hilnet control
  // (an ordinary process) took 8 s or more to start.
  const auto s = can_vm_run("bearing_can_swap.yaml", dir,
                            "--set 'swaps=[]' --set duration_s=10 --set realtime.controller_thread.fifo_priority=0 "
                            "--control 0.5 'activate bearing leadlag_b'");
  std::cout << "misses " << s["deadline_miss_rate"] << ", contact " << s["contact"] << "\n";
  const std::string control = file_text(dir + "/control.log");
  EXPECT_NE(control.find("leadlag_b: activate: ok (heartbeat: active; the plant applies its commands)"), std::string::npos) << control;
  ASSERT_EQ(s["control_requests"].size(), 1u) << s["control_requests"].dump();
  const auto& request = s["control_requests"][0];
  EXPECT_EQ(request["controller"], "leadlag_b");
  EXPECT_EQ(request["result"], "ok");

  // On the bus: the management frame naming node 2, then node 2's first
  // command with a strength above node 1's, for sample `raised_seq`, and
  // none such before the frame. A measurement frame's 8-bit seq is unwrapped
  // frame by frame (a frame missing from the log costs nothing); a command's
  // against the newest measurement, which it follows on the bus.
  can_log(dir, "--csv " + dir + "/decoded.csv");
  const auto frames = decoded_frames(dir + "/decoded.csv");
  int64_t newest = -1, raised_seq = -1;
  double node1_strength = -1.0, management_t_s = -1.0, raised_t_s = -1.0;
  for (const DecodedFrame& f : frames) {
    if (!f.crc_ok) continue;
    const auto low = static_cast<int64_t>(f.signals.count("seq") ? f.signals.at("seq") : 0.0);
    if (f.message == "bearing_measurement") newest = newest < 0 ? low : newest + ((low - newest) & 0xFF);
    if (f.message == "bearing_management" && f.signals.at("node") == 2 && management_t_s < 0) management_t_s = f.t_s;
    if (f.message == "bearing_command_node1") node1_strength = f.signals.at("strength");
    if (f.message != "bearing_command_node2" || node1_strength < 0 || f.signals.at("strength") <= node1_strength) continue;
    ASSERT_GE(management_t_s, 0.0) << "node 2 outbid node 1 before any management frame, at " << f.t_s;
    raised_seq = newest - ((newest - low) & 0xFF);
    raised_t_s = f.t_s;
    break;
  }
  ASSERT_GE(raised_seq, 0) << "node 2 never outbid node 1 after the management frame";

  // The plant: its first hand-over after that sample is to node 2, by
  // strength (node 1 had not been silent for a failover), on the arrival of
  // node 2's answer to a sample from raised_seq on (its time is that
  // sample's plus the answer's latency; earlier raised answers may have come
  // stale, or been superseded in a burst after an emulator pause); the plant
  // samples as node 2's from the next sample on, and node 2 keeps the plant
  // but for failovers while it is silent.
  const auto failover_after = read_json(dir + "/run/plant_stats.json")["failover_after_samples"].get<uint64_t>();
  const double period_s = 1.0 / s["sample_rate_hz"].get<double>();
  const auto owner = csv_column(dir + "/run/samples.csv", "controller_id");
  const auto latency_us = csv_column(dir + "/run/samples.csv", "latency_us");
  double handed_t_s = -1.0;
  for (const auto& t : s["takeovers"]) {
    if (t["t_s"].get<double>() < static_cast<double>(raised_seq) * period_s) continue;
    if (handed_t_s < 0) {
      EXPECT_EQ(t["from_id"], 1) << t.dump();
      EXPECT_EQ(t["to_id"], 2) << t.dump();
      EXPECT_LT(t["samples"].get<uint64_t>() + 1, failover_after) << "a failover, not the request: " << t.dump();
      handed_t_s = t["t_s"].get<double>();
    } else if (t["to_id"] == 1) {
      EXPECT_GE(t["samples"].get<uint64_t>() + 1, failover_after) << "node 1 took the plant from an answering node 2: " << t.dump();
    }
  }
  ASSERT_GE(handed_t_s, 0.0) << s["takeovers"].dump();
  int64_t answered_seq = -1;
  for (auto k = static_cast<std::size_t>(raised_seq); k < latency_us.size() && answered_seq < 0; ++k) {
    if (!latency_us[k].empty() && std::fabs(static_cast<double>(k) * period_s + std::stod(latency_us[k]) * 1e-6 - handed_t_s) < 1e-8) {
      answered_seq = static_cast<int64_t>(k);
    }
  }
  EXPECT_GE(answered_seq, raised_seq) << "no answer from sample " << raised_seq << " on arrived at the hand-over, " << handed_t_s << " s";
  std::size_t first_owned = static_cast<std::size_t>(raised_seq);
  while (first_owned < owner.size() && owner[first_owned] != "2") ++first_owned;
  EXPECT_EQ(first_owned, static_cast<std::size_t>(std::floor(handed_t_s / period_s)) + 1);
  EXPECT_EQ(s["takeovers"].back()["to_id"], 2) << s["takeovers"].dump();
  std::cout << "management frame to node 2's raised strength on the bus: " << (raised_t_s - management_t_s) * 1e3
            << " ms; node 2's control thread took the request at sample " << request["received_at_seq"]
            << ", its loop raised the strength at sample " << raised_seq << "; the plant took node 2's answer to sample "
            << answered_seq << " at " << handed_t_s << " s\n";
}

// A two-node run's first hand-over from node 1 to node 2 after 0.9 s (before
// it, either node's first command may come first) and the first back to node
// 1 after that; -1 where there is none.
struct HandOvers {
  double away_s = -1.0, back_s = -1.0;
  uint64_t away_samples = 0;  // the quiet samples the plant waited
};
HandOvers hand_overs(const nlohmann::json& s) {
  HandOvers h;
  for (const auto& t : s["takeovers"]) {
    const double t_s = t["t_s"].get<double>();
    if (t_s < 0.9) continue;
    if (t["from_id"] == 1 && t["to_id"] == 2 && h.away_s < 0) {
      h.away_s = t_s;
      h.away_samples = t["samples"].get<uint64_t>();
    }
    if (t["from_id"] == 2 && t["to_id"] == 1 && h.away_s >= 0 && h.back_s < 0) h.back_s = t_s;
  }
  return h;
}

// The active node goes bus-off for 0.1 s: it hears and sends nothing, the
// plant fails over to the standby after safety.failover_after_samples, and
// takes the stronger node back when it returns, as over DDS after a stall.
TEST(CanVm, ANodeOffTheBusFailsOverAndIsTakenBackWhenItReturns) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string dir = run_dir("can_vm_bus_off");
  const auto s = can_vm_run("bearing_can_swap.yaml", dir,
                            "--set 'swaps=[]' --set 'can.faults.bus_off=[{node: leadlag_a, at_s: 1.0, duration_s: 0.1}]'");
  expect_settled_real_time(s, kTwoNodeMissBound);
  const auto node_a = read_json(dir + "/run/controller_stats.json")["can_bus"]["bus_off"];
  EXPECT_EQ(node_a["episodes"], 1);
  EXPECT_GT(node_a["unheard_frames"].get<uint64_t>(), 100u);  // some 100 measurements, the other node's commands, ...
  const HandOvers h = hand_overs(s);
  ASSERT_GE(h.away_s, 0.0) << s["takeovers"].dump();
  EXPECT_GE(h.away_samples, 19u);
  ASSERT_GE(h.back_s, 0.0) << s["takeovers"].dump();
  EXPECT_NEAR(h.back_s - h.away_s, 0.1 - 0.019, 0.03);  // back when its 0.1 s are over
}

// The active node's agent stops beating at 1.0 s for 0.6 s while its loop
// still commands (a hung agent). The plant's heartbeat consumer takes it for
// failed 0.5 s after its last heartbeat (sent in the 0.2 s before 1.0 s),
// applies none of its commands, and the standby takes over
// failover_after_samples later; when it beats again (its first beat after
// 1.6 s: 0.20-0.23 s apart) the stronger node takes the plant back. The same
// run without the consumer (timeout 0): no hand-over, though the heartbeats
// stop the same. Hand-over times are the plant's emulated time, which holds
// still through an emulator pause, so the bounds allow the run's pauses.
TEST(CanVm, AnActiveNodeWhoseHeartbeatStopsIsTakenForFailedAndBack) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const std::string fault = "--set 'swaps=[]' --set 'can.faults.heartbeat_loss=[{node: leadlag_a, at_s: 1.0, duration_s: 0.6}]'";
  const std::string dir = run_dir("can_vm_heartbeat");
  const auto s = can_vm_run("bearing_can_swap.yaml", dir, fault);
  expect_settled_real_time(s, kTwoNodeMissBound);
  const auto& a = s["can_bus"]["nodes"]["leadlag_a"];
  EXPECT_EQ(a["heartbeat_losses"], 1) << a.dump();
  EXPECT_GT(a["commands_without_heartbeat"].get<uint64_t>(), 0u) << a.dump();
  EXPECT_GE(read_json(dir + "/run/controller_stats.json")["can_bus"]["injected"]["heartbeats_withheld"].get<uint64_t>(), 2u);
  const HandOvers h = hand_overs(s);
  const double paused_s = s.value("emulator_paused_s", 0.0);
  EXPECT_GE(h.away_s, 1.0 - 0.25 + 0.5 - paused_s) << s["takeovers"].dump();
  EXPECT_LE(h.away_s, 1.0 + 0.5 + 0.05) << s["takeovers"].dump();
  EXPECT_GE(h.back_s, 1.6 - paused_s) << s["takeovers"].dump();
  EXPECT_LE(h.back_s, 1.6 + 0.25) << s["takeovers"].dump();

  const std::string off = run_dir("can_vm_heartbeat_off");
  const auto s_off = can_vm_run("bearing_can_swap.yaml", off, fault + " --set can.heartbeat_timeout_s=0");
  const auto& a_off = s_off["can_bus"]["nodes"]["leadlag_a"];
  EXPECT_EQ(a_off["heartbeat_losses"], 0) << a_off.dump();
  EXPECT_EQ(a_off["commands_without_heartbeat"], 0) << a_off.dump();
  EXPECT_GE(read_json(off + "/run/controller_stats.json")["can_bus"]["injected"]["heartbeats_withheld"].get<uint64_t>(), 2u);
  // Node 1 kept the plant where the consumer had handed it over (a failover
  // after a stall of the loop elsewhere in the run is another matter).
  const HandOvers h_off = hand_overs(s_off);
  EXPECT_TRUE(h_off.away_s < 0 || h_off.away_s > 1.6 || h_off.away_s < 1.2) << s_off["takeovers"].dump();
}

// A foreign node floods the bus as fast as cangen sends (on vcan, faster
// than a bus carries; here it reached 35-48 % of the bus beside the loop) at
// the lowest priority of the plant's range. Each receiver charges its frames
// to its bus model as the bus time they take and the plant counts them
// foreign: the loop's frames win arbitration, each waiting at most for the
// flood frame on the bus, so the median round trip grows by at most two
// such frames, and the loop holds. Its miss rate is printed beside the
// same run without the flood, not bounded tighter than a lost loop: in this
// guest the loop's p99 sits near its 1 ms deadline, so the added bus time
// and the reading of each frame tip 3-5 % of samples over it (1 % alone).
// Counterpart: the same flood at a higher priority than the loop's frames
// takes the bus from them (and their places in the model's queue), and the
// loop misses far more, or is lost.
TEST(CanVm, AForeignNodeFloodingBelowTheLoopCostsItOnlyTheBusTimeAndAboveItTakesTheBus) {
  std::string why;
  if (!vm_available(&why)) GTEST_SKIP() << why;
  const auto alone = can_vm_run("bearing_can_realtime.yaml", run_dir("can_vm_flood_none"));
  const auto s = can_vm_run("bearing_can_realtime.yaml", run_dir("can_vm_flood_below"), "--flood '13F 0'");
  const auto& bus = s["can_bus"];
  const double frame_us = hilnet::can::classic_frame_bits_worst_case(8, false) / bus["bitrate_bps"].get<double>() * 1e6;
  const double p50_alone = alone["latency_us"]["p50"].get<double>(), p50 = s["latency_us"]["p50"].get<double>();
  std::cout << "alone: misses " << alone["deadline_miss_rate"] << ", latency p50 " << p50_alone << " us, bus load "
            << alone["can_bus"]["load"] << "\nflood below the loop: misses " << s["deadline_miss_rate"] << ", latency p50 " << p50
            << " us, bus load " << bus["load"] << ", foreign frames " << bus["foreign_frames"] << ", dropped by the model "
            << bus["dropped_frames"] << ", socket overflows " << bus["socket_overflows"] << "\n";
  expect_settled_real_time(s, kTwoNodeMissBound);
  EXPECT_GT(bus["foreign_frames"].get<uint64_t>(), 1000u) << bus.dump();
  EXPECT_GT(bus["load"].get<double>(), alone["can_bus"]["load"].get<double>() + 0.1) << "the model charged the flood no bus time: " << bus.dump();
  EXPECT_LT(p50 - p50_alone, 2 * frame_us) << "the flood cost the loop more than its bus time";

  const auto a = can_vm_run("bearing_can_realtime.yaml", run_dir("can_vm_flood_above"), "--flood '102 0'");
  std::cout << "flood above the loop: misses " << a["deadline_miss_rate"] << ", watchdog trips " << a["watchdog_trips"]
            << ", bus load " << a["can_bus"]["load"] << "\n";
  // 28-89 % in five runs here, each at least 3 x the flood below the loop.
  EXPECT_GT(a["deadline_miss_rate"].get<double>(), std::max(0.2, 2 * s["deadline_miss_rate"].get<double>())) << a.dump();
}

}  // namespace
