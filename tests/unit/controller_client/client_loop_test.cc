// The controller's loop against a scripted endpoint: what a forged or jumped
// measurement seq costs (controller_client/client_loop.cc, SeqCheck).
#include "controller_client/client_loop.h"
#include "plant_server/bearing_plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <thread>
#include <vector>

namespace hilnet {
namespace {

// Hands the loop the scripted measurements one at a time and keeps the
// commands it publishes; once the script is spent the loop idles out.
class ScriptedEndpoint final : public ControllerEndpoint {
 public:
  explicit ScriptedEndpoint(std::deque<Measurement> script) : script_(std::move(script)) {}
  bool read_descriptor(PlantDescriptor&, double) override { return false; }
  void publish_command(const Command& c) noexcept override { commands.push_back(c); }
  bool take_measurement(Measurement& m) noexcept override {
    if (script_.empty()) return false;
    m = script_.front();
    script_.pop_front();
    return true;
  }
  bool wait_measurement(int64_t) noexcept override {
    if (script_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return !script_.empty();
  }
  bool take_status(PlantStatus&) noexcept override { return false; }
  void publish_controller_status(const ControllerStatus&) override {}
  bool take_control_request(ControlRequest&) override { return false; }
  bool take_controller_status(ControllerStatus&) override { return false; }
  void set_ownership_strength(uint32_t) override {}

  std::vector<Command> commands;

 private:
  std::deque<Measurement> script_;
};

Measurement sample(uint64_t seq) {
  Measurement m;
  m.seq = seq;
  m.count = 1;
  m.counts[0] = 0;
  return m;
}

struct LoopResult {
  ClientStats stats;
  std::vector<uint64_t> answered;  // the seqs the loop published commands for
};

LoopResult run_script(const std::vector<uint64_t>& seqs) {
  std::deque<Measurement> script;
  for (uint64_t s : seqs) script.push_back(sample(s));
  ScriptedEndpoint endpoint(std::move(script));
  const BearingPlant plant{BearingParams{}};
  ControllerCore core(ControllerSettings{}, plant.descriptor("bearing", 5000.0));
  ControlBoard board(ControllerRole::kActive);
  ClientSettings settings;
  settings.idle_exit_s = 0.02;
  settings.expected_steps = seqs.size();
  const std::atomic<bool> stop{false};
  LoopResult r;
  r.stats = run_client(&core, endpoint, settings, board, stop);
  for (const Command& c : endpoint.commands) r.answered.push_back(c.seq);
  return r;
}

std::vector<uint64_t> range(uint64_t from, uint64_t to) {
  std::vector<uint64_t> v;
  for (uint64_t s = from; s < to; ++s) v.push_back(s);
  return v;
}

// A forged seq 4000 ahead lies inside the window a second's burst allows, so
// it is taken; the plant's own samples behind it then look old. The loop
// starts over from the third of them: two samples go unanswered.
TEST(ClientLoopSeq, AForgedJumpInsideTheWindowCostsTwoSamplesThenTheLoopResyncs) {
  std::vector<uint64_t> seqs = range(1, 11);
  seqs.push_back(4010);  // the forgery
  for (uint64_t s : range(11, 31)) seqs.push_back(s);
  const LoopResult r = run_script(seqs);
  EXPECT_EQ(r.stats.measurements_refused, 2u);
  EXPECT_EQ(r.stats.seq_resyncs, 1u);
  std::vector<uint64_t> expected = range(1, 11);
  expected.push_back(4010);
  for (uint64_t s : range(13, 31)) expected.push_back(s);
  EXPECT_EQ(r.answered, expected);
}

// Stray forgeries far outside the window are refused one by one; they do not
// follow one another, so they never move the loop off the plant's stream.
TEST(ClientLoopSeq, StrayForgeriesOutsideTheWindowAreRefusedAndCostNothing) {
  std::vector<uint64_t> seqs;
  std::vector<uint64_t> expected;
  for (uint64_t s = 1; s <= 30; ++s) {
    seqs.push_back(s);
    expected.push_back(s);
    if (s % 3 == 0) seqs.push_back((uint64_t{1} << 40) + s * 1'000'000);
  }
  const LoopResult r = run_script(seqs);
  EXPECT_EQ(r.stats.measurements_refused, 10u);
  EXPECT_EQ(r.stats.seq_resyncs, 0u);
  EXPECT_EQ(r.answered, expected);
}

// A forger that repeats its seq between the plant's samples cannot hold the
// loop on it: a re-send of the anchor does not break the count.
TEST(ClientLoopSeq, AForgerRepeatingItsSeqCannotHoldTheLoop) {
  std::vector<uint64_t> seqs = range(1, 11);
  seqs.push_back(4010);
  for (uint64_t s = 11; s < 31; ++s) {
    seqs.push_back(s);
    if (s < 13) seqs.push_back(4010);
  }
  const LoopResult r = run_script(seqs);
  EXPECT_EQ(r.stats.seq_resyncs, 1u);
  ASSERT_FALSE(r.answered.empty());
  EXPECT_EQ(r.answered.back(), 30u);
  EXPECT_EQ(std::count(r.answered.begin(), r.answered.end(), 13u), 1);  // back on the plant's stream from the third
}

// The same far-ahead seq three times is not a stream to follow: it stays
// refused (a forger's own seqs are ahead of the anchor).
TEST(ClientLoopSeq, RepeatedForgeriesAheadOfTheAnchorNeverResyncEarly) {
  std::vector<uint64_t> seqs = range(1, 6);
  for (int i = 0; i < 3; ++i) seqs.push_back(uint64_t{1} << 40);
  for (uint64_t s = 6; s < 9; ++s) seqs.push_back((uint64_t{1} << 40) + s);
  seqs.push_back(6);
  const LoopResult r = run_script(seqs);
  EXPECT_EQ(r.stats.measurements_refused, 6u);
  EXPECT_EQ(r.stats.seq_resyncs, 0u);
  EXPECT_EQ(r.answered, range(1, 7));
}

// Forgeries that jump around between refusals never chain: three refused in
// a row that do not follow each other do not resync.
TEST(ClientLoopSeq, RefusalsThatDoNotFollowEachOtherNeverResync) {
  std::vector<uint64_t> seqs = range(1, 6);
  for (uint64_t forged : {uint64_t{1} << 50, uint64_t{1} << 40, uint64_t{1} << 45, uint64_t{1} << 30}) seqs.push_back(forged);
  seqs.push_back(6);
  const LoopResult r = run_script(seqs);
  EXPECT_EQ(r.stats.measurements_refused, 4u);
  EXPECT_EQ(r.stats.seq_resyncs, 0u);
  EXPECT_EQ(r.answered, range(1, 7));
}

}  // namespace
}  // namespace hilnet
