// The CAN side that needs no kernel: frame durations (Davis et al. 2007 and
// exact stuffing), the bus model's serialisation and arbitration, the frame
// layout and its CRC, and the DBC that decodes it. The socket side is tested
// in a VM (CanVm.*); here it only says why it cannot run.
#include "deploy/cli/can_tools.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/stepper_plant.h"
#include "transport/socketcan/can_bus_timing.h"
#include "transport/socketcan/can_faults.h"
#include "transport/socketcan/can_frame_layout.h"
#include "transport/socketcan/socketcan_transport.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace hilnet::can {
namespace {

// Davis, Burns, Bril & Lukkien (2007), eq. (1): C = (g + 8s + 13 + floor((g + 8s - 1)/4)) tau_bit.
TEST(CanBusTiming, WorstCaseMatchesDavisEtAlForEveryDlc) {
  for (int n = 0; n <= 8; ++n) {
    const int g = 34;
    EXPECT_EQ(classic_frame_bits_worst_case(n, false), g + 8 * n + 13 + (g + 8 * n - 1) / 4) << n;
    const int ge = 54;
    EXPECT_EQ(classic_frame_bits_worst_case(n, true), ge + 8 * n + 13 + (ge + 8 * n - 1) / 4) << n;
  }
  // The figures everyone quotes: 135 bits for 8 bytes (11-bit ID), 160 for 29-bit; 135 us at 1 Mbit/s.
  EXPECT_EQ(classic_frame_bits_worst_case(8, false), 135);
  EXPECT_EQ(classic_frame_bits_worst_case(8, true), 160);
  EXPECT_EQ(classic_frame_bits_worst_case(0, false), 55);
}

TEST(CanBusTiming, ExactStuffingLiesBetweenNoStuffingAndTheWorstCase) {
  uint8_t zeros[8] = {}, alternating[8];
  for (auto& b : alternating) b = 0x55;
  for (int n = 0; n <= 8; ++n) {
    const int unstuffed = 34 + 8 * n + 13;
    for (const uint8_t* d : {zeros, alternating}) {
      const int exact = classic_frame_bits_exact(0x123, false, d, n);
      EXPECT_GE(exact, unstuffed) << n;
      EXPECT_LE(exact, classic_frame_bits_worst_case(n, false)) << n;
    }
    // Alternating bits need (almost) no stuffing; long runs of zeros need a lot.
    EXPECT_LT(classic_frame_bits_exact(0x555, false, alternating, n), classic_frame_bits_exact(0x000, false, zeros, n)) << n;
  }
  // All-zero ID and data: the stuffed region (SOF to CRC) of 34 + 8n bits
  // stuffs every 4 bits after the first five.
  EXPECT_GT(classic_frame_bits_exact(0x000, false, zeros, 8), 34 + 64 + 13 + 15);
}

TEST(CanBusTiming, FdFramesAreShorterAtAHigherDataRate) {
  EXPECT_EQ(fd_padded_length(9), 12);
  EXPECT_EQ(fd_padded_length(33), 48);
  EXPECT_EQ(fd_padded_length(64), 64);
  const double slow = fd_frame_time_s(64, 1e6, 1e6), fast = fd_frame_time_s(64, 1e6, 8e6);
  EXPECT_GT(slow, 5 * fast / 2);
  EXPECT_LT(fast, 150e-6);
  EXPECT_GT(fast, 60e-6);
}

TEST(CanBusModel, SerialisesFramesAndLetsTheLowestIdWinArbitration) {
  BusModel bus;
  // Three frames queued at once: delivered by ID, back to back.
  ASSERT_EQ(bus.offer(1000, 0x120, 100), 0);
  ASSERT_EQ(bus.offer(1000, 0x110, 100), 1);
  ASSERT_EQ(bus.offer(1000, 0x111, 100), 2);
  int slot = -1;
  int64_t t = 0;
  EXPECT_FALSE(bus.pop_delivered(1099, slot, t));  // nothing has been on the bus long enough
  ASSERT_TRUE(bus.pop_delivered(1100, slot, t));
  EXPECT_EQ(slot, 1);
  EXPECT_EQ(t, 1100);
  // A frame queued while the bus is busy, with the lowest ID of all, goes
  // next; it takes the slot just delivered.
  ASSERT_EQ(bus.offer(1150, 0x100, 50), 1);
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 2);  // 0x111 started at 1100, before 0x100 was queued
  EXPECT_EQ(t, 1200);
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 1);
  EXPECT_EQ(t, 1250);
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 0);
  EXPECT_EQ(t, 1350);
  EXPECT_EQ(bus.busy_ns(), 350);
  EXPECT_EQ(bus.max_wait_ns(), 250);  // 0x120 waited from 1000 to 1250
  EXPECT_EQ(bus.next_event_ns(), INT64_MAX);
  EXPECT_EQ(bus.dropped(), 0u);
}

// A node flooding the bus at a low priority fills the model's queue; a
// frame of a lower ID still gets in (the flood's newest frame gives way)
// and waits for one flood frame on the bus at most, as arbitration has it.
// A frame of a higher ID than every waiting one is dropped. No two frames
// the model holds share a slot.
TEST(CanBusModel, AFloodAtALowPriorityCostsAHigherFrameOnlyTheFrameOnTheBus) {
  BusModel bus;
  std::set<int> held;
  for (int i = 0; i < BusModel::kCapacity + 1; ++i) {
    const int slot = bus.offer(1000 + i, 0x13F, 100);
    ASSERT_GE(slot, 0);
    EXPECT_TRUE(held.insert(slot).second) << "slot " << slot << " handed out twice";
    if (i == 0) {
      int delivered_slot = -1;
      int64_t t = 0;
      EXPECT_FALSE(bus.pop_delivered(1000, delivered_slot, t));  // the first flood frame is on the bus until 1100
    }
  }
  EXPECT_EQ(bus.offer(1100, 0x13F, 100), -1);  // the same low ID: refused, the queue is full
  EXPECT_EQ(bus.offer(1100, 0x13F + 1, 100), -1);
  const int measurement = bus.offer(1050, 0x110, 100);
  ASSERT_GE(measurement, 0);
  EXPECT_TRUE(held.count(measurement)) << "the measurement took the slot the flood's newest frame gave up";
  EXPECT_EQ(bus.dropped(), 3u);
  int slot = -1;
  int64_t t = 0;
  ASSERT_TRUE(bus.pop_delivered(100000, slot, t));
  EXPECT_EQ(t, 1100);  // the flood frame that was on the bus
  ASSERT_TRUE(bus.pop_delivered(100000, slot, t));
  EXPECT_EQ(slot, measurement);
  EXPECT_EQ(t, 1200);  // queued at 1050: 50 ns for the rest of the flood frame on the bus, then its own 100
}

PlantDescriptor bearing_descriptor() { return BearingPlant(BearingParams{}).descriptor("bearing", 5000.0); }

// The bearing's measurement frame for sample seq with one A/D reading.
Frame bearing_measurement_frame(const FrameLayout& layout, uint64_t seq, int32_t counts) {
  Measurement m;
  m.seq = seq;
  m.count = 1;
  m.counts[0] = counts;
  Frame f;
  layout.pack_measurement(m, f);
  return f;
}

TEST(CanFrameLayout, BearingFramesRoundTripAndTheCrcCatchesACorruptBit) {
  const PlantDescriptor d = bearing_descriptor();
  const FrameLayout layout(d, 0x100, false);
  EXPECT_EQ(layout.measurement_bytes(), 4);
  EXPECT_EQ(layout.command_bytes(), 7);
  Frame f = bearing_measurement_frame(layout, 1234, -3210);
  EXPECT_EQ(f.id, 0x110u);
  Measurement back;
  ASSERT_TRUE(layout.unpack_measurement(f, 1233, back));
  EXPECT_EQ(back.seq, 1234u);
  EXPECT_EQ(back.counts[0], -3210);
  f.data[1] ^= 0x04;
  EXPECT_FALSE(layout.unpack_measurement(f, 1233, back));

  Command c;
  c.seq = 1234;
  c.controller_id = 7;
  c.count = 2;
  c.values[0] = 0.2 - 0.05;
  c.values[1] = 0.2 + 0.05;
  layout.pack_command(c, f);
  EXPECT_EQ(f.id, 0x127u);  // node 7's command ID
  Command cb;
  ASSERT_TRUE(layout.unpack_command(f, 1234, cb));
  EXPECT_EQ(cb.seq, 1234u);
  EXPECT_EQ(cb.controller_id, 7u);
  const double q = d.commands[0].si_per_count;  // the D/A's step: nothing the plant keeps is lost
  EXPECT_NEAR(cb.values[0], c.values[0], q / 2);
  EXPECT_NEAR(cb.values[1], c.values[1], q / 2);
}

TEST(CanFrameLayout, SequenceNumbersSurviveTheWrapAndTooBigAPlantIsRefused) {
  EXPECT_EQ(restore_seq(0x02, 0x1FE), 0x202u);
  EXPECT_EQ(restore_seq(0xFE, 0x201), 0x1FEu);
  EXPECT_EQ(restore_seq(5, kNoSeq), 5u);
  PlantDescriptor big = bearing_descriptor();
  for (int i = 0; i < 3; ++i) big.measurements.push_back(big.measurements[0]);
  EXPECT_THROW(FrameLayout(big, 0x100, false), std::invalid_argument);
  EXPECT_NO_THROW(FrameLayout(big, 0x100, true));
}

// The frame as candump -L writes it: ID#HEX.
std::string candump_text(const Frame& f) {
  char b[3 * 64 + 8];
  int k = std::snprintf(b, sizeof b, "%03X#", f.id);
  for (int i = 0; i < f.len; ++i) k += std::snprintf(b + k, sizeof b - static_cast<std::size_t>(k), "%02X", f.data[i]);
  return b;
}

// The catalogue's check value of CRC-8/SAE-J1850 (init 0xFF, poly 0x1D, xor-out 0xFF): a reference outside this project.
TEST(CanFrameLayout, TheCrcIsSaeJ1850ByTheCataloguesCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc8_sae_j1850(reinterpret_cast<const uint8_t*>(text), 9), 0x4B);
  const uint8_t id_then_nothing[2] = {0x02, 0x01};  // hilnet's CRC of a frame is the same over its ID bytes first
  EXPECT_EQ(crc8(0x102, nullptr, 0), crc8_sae_j1850(id_then_nothing, 2));
}

// Every message of both plants, each frame worked out by hand from the
// layout in can_frame_layout.h (IDs from the offsets, codes from the DBC's
// factors, little endian, the CRC computed outside this code): the packer
// must give exactly these bytes, and the DBC must decode them to the values.
TEST(CanGoldenFrames, EveryMessageEncodesToTheBytesWorkedOutByHand) {
  const PlantDescriptor bearing = bearing_descriptor();
  const FrameLayout b(bearing, 0x100, false);
  Frame f;
  NmtRequest nmt;  // activate node 2 at sample 15000, cold; the active one becomes standby
  nmt.action = ControlRequest::Action::kActivate;
  nmt.node = 2;
  nmt.previous = ControllerRole::kStandby;
  nmt.cold = true;
  nmt.at_seq = 15000;
  b.pack_nmt(nmt, f);
  EXPECT_EQ(candump_text(f), "100#000211983A000080");
  b.pack_descriptor(f);
  EXPECT_EQ(candump_text(f), "101#010102881302002C");  // bearing, 1 measurement, 2 commands, 5000 Hz, layout 2
  b.pack_plant_status({1, 0, 0x2A}, f);
  EXPECT_EQ(candump_text(f), "103#01002AE9");
  EXPECT_EQ(candump_text(bearing_measurement_frame(b, 0x12A, -1234)), "110#2A2EFB76");
  Measurement warm;
  warm.flags = kFlagWarmup;
  warm.count = 1;
  b.pack_measurement(warm, f);
  EXPECT_EQ(candump_text(f), "111#00000009");
  Command c;
  c.seq = 0x22A;
  c.controller_id = 1;
  c.strength = 10;
  c.count = 2;
  c.values[0] = 0.5;    // 806 codes of 0.6201171875 mA
  c.values[1] = -0.25;  // -403 codes
  b.pack_command(c, f);
  EXPECT_EQ(candump_text(f), "121#2A0A26036DFE1B");
  Command echo;  // node 2's answer to warm-up traffic: no sample, seq byte 0xFF
  echo.seq = kNoSeq;
  echo.controller_id = 2;
  echo.strength = 5;
  echo.count = 2;
  b.pack_command(echo, f);
  EXPECT_EQ(candump_text(f), "12A#FF050000000031");
  b.pack_heartbeat(2, ControllerRole::kStandby, 5, f);
  EXPECT_EQ(candump_text(f), "132#0105BB");
  b.pack_hello(1, f);
  EXPECT_EQ(candump_text(f), "139#74");

  const PlantDescriptor stepper = StepperPlant(StepperParams{}).descriptor("stepper", 2000.0);
  const FrameLayout st(stepper, 0x140, false);
  st.pack_descriptor(f);
  EXPECT_EQ(candump_text(f), "141#020202D00702004A");
  Measurement m;
  m.seq = 7;
  m.count = 2;
  m.counts[0] = 400;      // y1: 10 um in 25 nm counts
  m.counts[1] = 4000000;  // y2: 10 mm in 2.5 nm counts, 32-bit
  st.pack_measurement(m, f);
  EXPECT_EQ(candump_text(f), "150#07900100093D006C");
  Command sc;
  sc.seq = 7;
  sc.controller_id = 1;
  sc.strength = 10;
  sc.count = 2;
  sc.values[0] = 10.0;  // f1: 1638 codes of 200/32767 N
  sc.values[1] = -5.0;  // f2: -3277 codes of 50/32767 N
  st.pack_command(sc, f);
  EXPECT_EQ(candump_text(f), "161#070A660633F309");

  // The committed DBC decodes each of them, every CRC good.
  const auto dir = std::filesystem::temp_directory_path() / ("hilnet_golden_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream log(dir / "candump.log");
    int i = 0;
    for (const char* frame : {"100#000211983A000080", "101#010102881302002C", "103#01002AE9", "110#2A2EFB76", "111#00000009",
                              "121#2A0A26036DFE1B", "12A#FF050000000031", "132#0105BB", "139#74", "141#020202D00702004A",
                              "150#07900100093D006C", "161#070A660633F309"}) {
      log << "(" << 1 + i++ * 0.001 << ") vcan0 " << frame << "\n";
    }
  }
  CanLogOptions o;
  o.log_path = (dir / "candump.log").string();
  o.dbc_path = std::string(HILNET_SOURCE_DIR) + "/idl/hilnet_can.dbc";
  o.csv_path = (dir / "decoded.csv").string();
  const auto j = analyse_can_log(o);
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["crc_errors"], 0);
  EXPECT_EQ(j["unknown_ids"], 0);
  std::ifstream csv(o.csv_path);
  std::stringstream all;
  all << csv.rdbuf();
  for (const char* decoded : {"bearing_management,1,action=0;node=2;previous_role=1;cold=1;at_seq=15000",
                              "bearing_descriptor,1,plant_kind=1;measurement_channels=1;command_channels=2;sample_rate=5000;layout_version=2",
                              "bearing_plant_status,1,applied_node=1;flags=0;seq=42",
                              "bearing_measurement,1,seq=42;position=-9.56532674784e-06",
                              "bearing_command_node1,1,seq=42;strength=10;coil1_current=0.499814453125;coil2_current=-0.249907226563",
                              "bearing_warmup_answer_node2,1,seq=255;strength=5;coil1_current=0;coil2_current=0",
                              "bearing_heartbeat_node2,1,role=1;strength=5",
                              "stepper_measurement,1,seq=7;y1=1e-05;y2=0.01",
                              "stepper_command_node1,1,seq=7;strength=10;f1=9.99786370434;f2=-5.00045777764"}) {
    EXPECT_NE(all.str().find(decoded), std::string::npos) << decoded << "\n" << all.str();
  }
  std::filesystem::remove_all(dir);
}

// Each node has IDs of its own, and every ID of the plant's range is one message.
TEST(CanFrameLayout, EveryNodeHasIdsOfItsOwn) {
  const FrameLayout layout(bearing_descriptor(), 0x100, false);
  std::set<std::pair<int, uint32_t>> seen;
  int known = 0;
  for (uint32_t id = 0x100; id <= 0x13F; ++id) {
    const FrameId which = layout.classify(id);
    if (which.kind == FrameKind::kOther) continue;
    ++known;
    EXPECT_TRUE(seen.insert({static_cast<int>(which.kind), which.node}).second) << std::hex << id;
  }
  EXPECT_EQ(known, 5 + 4 * static_cast<int>(kMaxNodes));
  EXPECT_EQ(layout.classify(0x0FF).kind, FrameKind::kOther);
  EXPECT_EQ(layout.classify(0x140).kind, FrameKind::kOther);
  Command c;
  c.count = 2;
  Frame f;
  for (uint32_t n = 1; n <= kMaxNodes; ++n) {
    c.controller_id = n;
    c.seq = 5;
    layout.pack_command(c, f);
    Command back;
    ASSERT_TRUE(layout.unpack_command(f, 5, back));
    EXPECT_EQ(back.controller_id, n);
    EXPECT_EQ(layout.classify(f.id).kind, FrameKind::kCommand);
  }
  // A management frame asking what the bus cannot carry (a parameter set, node 0) is not one.
  NmtRequest r;
  r.node = 1;
  layout.pack_nmt(r, f);
  NmtRequest back;
  EXPECT_TRUE(layout.unpack_nmt(f, back));
  f.data[0] = static_cast<uint8_t>(ControlRequest::Action::kSet);
  f.data[7] = crc8(f.id, f.data.data(), 7);
  EXPECT_FALSE(layout.unpack_nmt(f, back));
  f.data[0] = 0;
  f.data[1] = 0;
  f.data[7] = crc8(f.id, f.data.data(), 7);
  EXPECT_FALSE(layout.unpack_nmt(f, back));
  // Nor one that would make the active one stay active, or a cold standby.
  r.previous = ControllerRole::kActive;
  layout.pack_nmt(r, f);
  EXPECT_FALSE(layout.unpack_nmt(f, back));
  r.previous = ControllerRole::kStandby;
  r.action = ControlRequest::Action::kStandby;
  r.cold = true;
  layout.pack_nmt(r, f);
  EXPECT_FALSE(layout.unpack_nmt(f, back));
}

// Seeded faults: the rate holds, bursts are whole, a seed repeats itself and nodes differ.
TEST(CanFaults, RatesHoldBurstsAreWholeAndSeedsRepeat) {
  CanFaults f;
  f.corrupt_rate = 0.01;
  FaultDraw a(f, 1, 0), again(f, 1, 0), other(f, 2, 0);
  int corrupted = 0, differ = 0;
  for (int i = 0; i < 100000; ++i) {
    const FrameFate x = a.next();
    corrupted += x == FrameFate::kCorrupted;
    EXPECT_EQ(x, again.next());
    differ += x != other.next();
  }
  EXPECT_NEAR(corrupted, 1000, 4 * 31.5);  // binomial: sigma = sqrt(100000 * 0.01 * 0.99)
  EXPECT_GT(differ, 0);
  f.corrupt_rate = 0.0;
  f.drop_rate = 0.01;
  f.burst_frames = 5;
  FaultDraw bursts(f, 0, 0);
  int run = 0, runs = 0;
  for (int i = 0; i < 100000; ++i) {
    const FrameFate x = bursts.next();
    EXPECT_NE(x, FrameFate::kCorrupted);
    if (x == FrameFate::kDropped) {
      ++run;
    } else if (run > 0) {
      EXPECT_EQ(run % 5, 0) << run;  // back-to-back events make a longer run, never a broken one
      ++runs;
      run = 0;
    }
  }
  EXPECT_GT(runs, 700);  // about 100000 / (1/0.01 + 5 - 1) events
  EXPECT_LT(runs, 1300);
  FaultDraw none(CanFaults{}, 0, 0);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(none.next(), FrameFate::kDelivered);
}

// The committed idl/hilnet_can.dbc is what the layout produces, and it decodes a logged frame.
TEST(CanDbc, CommittedFileMatchesTheLayoutAndDecodesFrames) {
  std::ifstream in(std::string(HILNET_SOURCE_DIR) + "/idl/hilnet_can.dbc");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), make_dbc()) << "regenerate with: hilnet can-dbc --out idl/hilnet_can.dbc";

  const PlantDescriptor d = bearing_descriptor();
  const FrameLayout layout(d, 0x100, false);
  const Frame f = bearing_measurement_frame(layout, 300, -1000);
  const auto dir = std::filesystem::temp_directory_path() / ("hilnet_dbc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  char line[200];
  int k = std::snprintf(line, sizeof line, "(1.000000) vcan0 %03X#", f.id);
  for (int i = 0; i < f.len; ++i) k += std::snprintf(line + k, sizeof line - static_cast<std::size_t>(k), "%02X", f.data[i]);
  std::ofstream(dir / "candump.log") << line << "\n(1.000200) vcan0 110#00000000\n";
  CanLogOptions o;
  o.log_path = (dir / "candump.log").string();
  o.dbc_path = std::string(HILNET_SOURCE_DIR) + "/idl/hilnet_can.dbc";
  o.csv_path = (dir / "decoded.csv").string();
  const auto j = analyse_can_log(o);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["crc_errors"], 1);  // the hand-made second frame
  EXPECT_EQ(j["messages"]["bearing_measurement"], 2);
  std::ifstream csv(o.csv_path);
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  char expect[80];
  std::snprintf(expect, sizeof expect, "seq=44;position=%.12g", -1000 * d.measurements[0].si_per_count);  // 300 mod 256
  EXPECT_NE(row.find(expect), std::string::npos) << row;
  EXPECT_DOUBLE_EQ(j["bits"].get<double>(), 2.0 * classic_frame_bits_worst_case(4, false));
  std::filesystem::remove_all(dir);
}

// On a host without SocketCAN the transport says so; the CanVm tests run it for real.
TEST(SocketCan, AvailableOrSaysWhyNot) {
  std::string why;
  if (socketcan_available(&why)) {
    GTEST_SKIP() << "this kernel has SocketCAN; nothing to explain";
  }
  EXPECT_NE(why.find("AF_CAN"), std::string::npos) << why;
  CanSettings s;
  EXPECT_THROW(make_plant_endpoint(s, bearing_descriptor(), 0b10), std::runtime_error);
}

}  // namespace
}  // namespace hilnet::can
