// In-process mode: the same plant, session, loop and controller objects wired
// directly, no transport. For tests and the fastest sweeps. Not real-time safe.
#pragma once

#include "controller_client/controller_core.h"
#include "plant_server/sample_log.h"
#include "plant_server/server_loop.h"
#include "run/scenario.h"

#include <string>

namespace hilnet {

// The lockstep peer in process: the controller answers each sample at once,
// exactly as the controller process would (bumpless from the first sample).
// Real-time safe once constructed.
class InProcessPeer final : public LockstepPeer {
 public:
  explicit InProcessPeer(ControllerCore& core) : core_(core) {}
  void send(const Measurement& m) noexcept override {
    if (!failure_.empty()) return;  // a failed law answers no more: the plant's watchdog decides
    if (!started_) core_.initialize_bumpless(m);
    started_ = true;
    core_.step(m, last_);
    if (!core_.failure().empty()) {
      failure_ = core_.failure();
      last_.seq = kNoSeq;
      failed_at_seq_ = m.seq;
      return;
    }
    ++steps_;
  }
  bool receive(uint64_t seq, double, Command& c) noexcept override {
    if (last_.seq != seq) return false;
    c = last_;
    return true;
  }
  uint64_t steps() const { return steps_; }
  const std::string& failure() const { return failure_; }
  uint64_t failed_at_seq() const { return failed_at_seq_; }

 private:
  ControllerCore& core_;
  Command last_;
  bool started_ = false;
  uint64_t steps_ = 0;
  std::string failure_;
  uint64_t failed_at_seq_ = kNoSeq;
};

struct InprocessResult {
  std::string failure;      // why the control law failed mid-run ("" when it did not)
  SampleColumns samples;    // without samples.csv: the samples in memory
};

// Runs the scenario in lockstep in this process and writes plant_stats.json,
// controller_stats.json and, with write_csv, samples.csv into out_dir;
// without, the samples come back in memory.
InprocessResult run_inprocess(const Scenario& s, const std::string& out_dir, bool write_csv);

}  // namespace hilnet
