// What hilnet run's progress line and hilnet echo print (issue 18, item 4).
#include "deploy/cli/echo_command.h"
#include "deploy/cli/run_progress.h"
#include "common/config_node.h"

#include <gtest/gtest.h>

namespace hilnet {
namespace {

PlantDescriptor bearing_descriptor() {
  PlantDescriptor d;
  d.plant = "bearing";
  d.instance = "bearing";
  d.sample_rate_hz = 5000;
  d.measurements.push_back({"position", "m", 1.5e-9, 1.0, 100.0, -1e-3, 1e-3, 0.0});
  d.commands.push_back({"coil1_current", "A", 1e-3, 1.0, 0.0, 0.0, 3.0, 1.0});
  d.commands.push_back({"coil2_current", "A", 1e-3, 1.0, 0.0, 0.0, 3.0, 1.0});
  return d;
}

TEST(ProgressLine, SaysTimeSamplesLatencyMissesAndTheControllerByName) {
  Scenario s;
  s.controllers.resize(2);
  s.controllers[0].name = "leadlag";
  s.controllers[0].settings.controller_id = 1;
  s.controllers[1].name = "sliding";
  s.controllers[1].settings.controller_id = 2;
  const auto p = nlohmann::json::parse(R"({"t_s": 1.25, "duration_s": 3, "samples": 6250, "latency_p50_us": 57.14,
    "latency_p99_us": 182.0, "deadline_misses": 3, "samples_counted": 6000, "active_controller_id": 2})");
  EXPECT_EQ(progress_text(p, s), "t 1.250/3.000 s  6250 samples  latency p50 57.1 us p99 182.0 us  misses 3 (0.05 %)  sliding");
  // Before any command, and an id the scenario does not name.
  EXPECT_NE(progress_text(nlohmann::json::parse(R"({"active_controller_id": 0})"), s).find("no command yet"), std::string::npos);
  EXPECT_NE(progress_text(nlohmann::json::parse(R"({"active_controller_id": 77})"), s).find("controller id 77"), std::string::npos);
  // A file with the wrong types prints zeros, not an exception.
  EXPECT_NE(progress_text(nlohmann::json::parse(R"({"t_s": "x", "samples": [1]})"), s).find("t 0.000/0.000 s  0 samples"),
            std::string::npos);
}

TEST(Echo, AMeasurementIsDecodedWithTheDescriptorsNamesUnitsAndScale) {
  Measurement m;
  m.seq = 42;
  m.t_sample_ns = 8'400'000;
  m.count = 1;
  m.counts[0] = 1100;
  m.applied_count = 2;
  m.applied[0] = 1.25;
  m.applied[1] = 0.75;
  m.applied_seq = 41;
  m.applied_controller_id = 1;
  m.flags = kFlagContact;
  const PlantDescriptor d = bearing_descriptor();
  EXPECT_EQ(echo_text(m, &d),
            "---\nseq: 42\nt_s: 0.0084\nmeasured:\n  position: {value: 1.5e-06, counts: 1100}  # m\n"
            "applied:\n  coil1_current: 1.25  # A\n  coil2_current: 0.75  # A\napplied_seq: 41\napplied_controller_id: 1\n"
            "flags: [contact]\n");
  // Without a descriptor: the raw counts.
  EXPECT_NE(echo_text(m, nullptr).find("  - {counts: 1100}"), std::string::npos);
}

TEST(Echo, StringsFromTheWireCannotDriveTheTerminal) {
  ControllerStatus st;
  st.name = "evil\033]0;owned\007\n  role: active";
  const std::string text = echo_text(st, nullptr);
  EXPECT_EQ(text.find('\033'), std::string::npos);
  EXPECT_EQ(text.find('\007'), std::string::npos);
  EXPECT_NE(text.find(R"(name: "evil\x1b]0;owned\x07\x0a  role: active")"), std::string::npos) << text;
  // A channel name from a forged descriptor is quoted, not written as a key.
  PlantDescriptor d = bearing_descriptor();
  d.measurements[0].name = "x\033[2J";
  Measurement m;
  m.count = 1;
  EXPECT_EQ(echo_text(m, &d).find('\033'), std::string::npos);
}

TEST(Echo, TopicsByKindOrFullNameAndNothingElse) {
  EchoOptions o;
  parse_echo_topic("measurement", o);
  EXPECT_EQ(o.topic, TopicKind::kMeasurement);
  EXPECT_EQ(o.plant, "bearing");
  parse_echo_topic("hilnet/stage_a/controller_status", o);
  EXPECT_EQ(o.topic, TopicKind::kControllerStatus);
  EXPECT_EQ(o.plant, "stage_a");
  EXPECT_THROW(parse_echo_topic("measurments", o), ConfigError);
  EXPECT_THROW(parse_echo_topic("hilnet/../../etc/measurement", o), ConfigError);
  EXPECT_THROW(parse_echo_topic("hilnet/bearing", o), ConfigError);
}

}  // namespace
}  // namespace hilnet
