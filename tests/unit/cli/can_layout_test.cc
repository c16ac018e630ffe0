// The CAN side that needs no kernel: frame durations (Davis et al. 2007 and
// exact stuffing), the bus model's serialisation and arbitration, the frame
// layout and its CRC, and the DBC that decodes it. The socket side is tested
// in a VM (CanVm.*); here it only says why it cannot run.
#include "deploy/cli/can_tools.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/stepper_plant.h"
#include "transport/socketcan/can_bus_timing.h"
#include "transport/socketcan/can_frame_layout.h"
#include "transport/socketcan/socketcan_transport.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
  ASSERT_TRUE(bus.offer(1000, 0x120, 100, 0));
  ASSERT_TRUE(bus.offer(1000, 0x110, 100, 1));
  ASSERT_TRUE(bus.offer(1000, 0x111, 100, 2));
  int slot = -1;
  int64_t t = 0;
  EXPECT_FALSE(bus.pop_delivered(1099, slot, t));  // nothing has been on the bus long enough
  ASSERT_TRUE(bus.pop_delivered(1100, slot, t));
  EXPECT_EQ(slot, 1);
  EXPECT_EQ(t, 1100);
  // A frame queued while the bus is busy, with the lowest ID of all, goes next.
  ASSERT_TRUE(bus.offer(1150, 0x100, 50, 3));
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 2);  // 0x111 started at 1100, before 0x100 was queued
  EXPECT_EQ(t, 1200);
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 3);
  EXPECT_EQ(t, 1250);
  ASSERT_TRUE(bus.pop_delivered(10000, slot, t));
  EXPECT_EQ(slot, 0);
  EXPECT_EQ(t, 1350);
  EXPECT_EQ(bus.busy_ns(), 350);
  EXPECT_EQ(bus.max_wait_ns(), 250);  // 0x120 waited from 1000 to 1250
  EXPECT_EQ(bus.next_event_ns(), INT64_MAX);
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
  EXPECT_EQ(f.id, 0x120u);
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
  EXPECT_THROW(make_plant_endpoint(s, bearing_descriptor()), std::runtime_error);
}

}  // namespace
}  // namespace hilnet::can
