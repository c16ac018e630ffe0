// A controller's control thread: answers operator requests (activate,
// standby, shadow, exit, set), carries out the scenario's scheduled swaps,
// re-designs the law for live tuning off the real-time loop, and publishes
// the controller's status. Not real-time safe; it never blocks the loop.
#pragma once

#include "controller_client/control_board.h"
#include "controller_client/controller_core.h"
#include "transport/transport.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hilnet {

struct AgentSettings {
  std::string name;                  // this controller's name among the plant's controllers
  uint32_t strength = 10;            // its command writer's ownership strength now
  uint32_t strongest_configured = 10;  // the highest strength any controller of the scenario starts with
  nlohmann::json params;             // the controller file's tree, for live tuning
  ControllerSettings settings;       // as configured (reference, id)
  double sample_rate_hz = 5000.0;
  double status_period_s = 0.2;
  // The scenario's swaps, as requests every controller of the plant receives.
  std::vector<ControlRequest> scheduled;
};

// One handled request, for controller_stats.json.
struct HandledRequest {
  ControlRequest request;
  std::string result;      // "ok" or why it was refused
  uint64_t received_at_seq = kNoSeq;  // the loop's last sample when the request arrived (kNoSeq: scheduled)
  double design_us = 0.0;             // set: time to validate and re-design the law
};

class ControlAgent {
 public:
  ControlAgent(AgentSettings settings, ControllerEndpoint& endpoint, ControlBoard& board,
               const PlantDescriptor& plant, std::unique_ptr<ControllerCore> initial);
  ~ControlAgent();

  ControllerCore* current() const noexcept { return current_.get(); }
  // The thread body: runs until stop is set.
  void run(const std::atomic<bool>& stop);
  // After run() returned.
  const std::vector<HandledRequest>& handled() const noexcept { return handled_; }
  uint32_t strength() const noexcept { return settings_.strength; }

 private:
  void handle(const ControlRequest& r, uint64_t now_seq);
  // The request's result: said in the status, and kept for controller_stats.json (the first ones).
  void note_handled(const ControlRequest& r, const std::string& result, uint64_t received_at_seq, double design_us);
  void prepare_due(uint64_t now_seq);
  std::string retune(const std::string& args, uint64_t at_seq);
  void collect_retired();
  void publish_status();
  uint32_t strongest_known() const;

  AgentSettings settings_;
  ControllerEndpoint& endpoint_;
  ControlBoard& board_;
  PlantDescriptor plant_;
  std::unique_ptr<ControllerCore> current_;
  std::unique_ptr<ControllerCore> posted_;   // handed to the loop, not yet taken
  std::unique_ptr<ControllerCore> cold_core_;  // a cold activation's fresh law, until the loop takes or returns it
  ControllerSettings current_settings_;
  nlohmann::json current_params_;
  std::vector<ControlRequest> waiting_;      // role changes not yet due for preparation
  std::map<std::string, uint32_t> peer_strengths_;  // at most kMaxPeers names, each at most kStrongestHeard
  std::map<uint64_t, uint64_t> received_at_seq_;  // waiting request id -> the loop's last sample when it arrived
  std::vector<HandledRequest> handled_;            // the first kMaxHandled
  uint64_t last_request_id_ = 0;
  std::string last_result_;
  int64_t start_ns_ = 0;
};

}  // namespace hilnet
