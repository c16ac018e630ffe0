// The control agent against what the wire can send it: statuses and requests
// from anyone on the domain (controller_client/control_agent.cc).
#include "controller_client/control_agent.h"
#include "plant_server/bearing_plant.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <thread>

namespace hilnet {
namespace {

// Hands the agent scripted controller statuses and control requests, and
// keeps the statuses and the ownership strength it publishes.
class WireEndpoint final : public ControllerEndpoint {
 public:
  bool read_descriptor(PlantDescriptor&, double) override { return false; }
  void publish_command(const Command&) noexcept override {}
  bool take_measurement(Measurement&) noexcept override { return false; }
  bool wait_measurement(int64_t) noexcept override { return false; }
  bool take_status(PlantStatus&) noexcept override { return false; }
  void publish_controller_status(const ControllerStatus& s) override { published.push_back(s); }
  bool take_control_request(ControlRequest& r) override { return take(requests, r); }
  bool take_controller_status(ControllerStatus& s) override { return take(statuses, s); }
  void set_ownership_strength(uint32_t s) override { strength = s; }

  std::deque<ControllerStatus> statuses;
  std::deque<ControlRequest> requests;
  std::vector<ControllerStatus> published;
  uint32_t strength = 0;

 private:
  template <typename T>
  static bool take(std::deque<T>& q, T& out) {
    if (q.empty()) return false;
    out = q.front();
    q.pop_front();
    return true;
  }
};

ControllerStatus status_of(const std::string& name, uint32_t strength) {
  ControllerStatus s;
  s.name = name;
  s.strength = strength;
  return s;
}

ControlRequest request(uint64_t id, ControlRequest::Action action, const std::string& target, uint64_t at_seq) {
  ControlRequest r;
  r.id = id;
  r.action = action;
  r.target = target;
  r.at_seq = at_seq;
  r.previous = ControllerRole::kStandby;
  return r;
}

struct AgentRun {
  std::vector<HandledRequest> handled;
  uint32_t strength = 0;
  bool handed_over = false;  // a role change was posted to the loop
};

// One agent, `name`, in `role`, the loop at sample 1000, fed the script for 50 ms.
AgentRun run_agent(const std::string& name, ControllerRole role, std::deque<ControllerStatus> statuses,
                   std::deque<ControlRequest> requests) {
  WireEndpoint endpoint;
  endpoint.statuses = std::move(statuses);
  endpoint.requests = std::move(requests);
  const BearingPlant plant{BearingParams{}};
  const PlantDescriptor d = plant.descriptor("bearing", 5000.0);
  ControlBoard board(role);
  board.last_seq.store(1000);
  AgentSettings settings;
  settings.name = name;
  ControlAgent agent(settings, endpoint, board, d, std::make_unique<ControllerCore>(ControllerSettings{}, d));
  std::atomic<bool> stop{false};
  std::thread t([&] { agent.run(stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop.store(true);
  t.join();
  AgentRun r{agent.handled(), agent.strength(), false};
  RoleChange change;
  r.handed_over = board.take_due_role_change(~uint64_t{0} - 1, change);
  return r;
}

// A status claiming the highest strength there is used to make the next
// activation's strength wrap to 0, below everyone's.
TEST(ControlAgent, AnActivationOutbidsAPeerClaimingTheHighestStrengthWithoutWrapping) {
  const AgentRun r = run_agent("me", ControllerRole::kStandby, {status_of("liar", 0xFFFFFFFFu)},
                               {request(1, ControlRequest::Action::kActivate, "me", 1010)});
  ASSERT_EQ(r.handled.size(), 1u);
  EXPECT_EQ(r.handled[0].result, "ok");
  EXPECT_GT(r.strength, 1u << 30);  // above every strength a scenario may configure
  EXPECT_TRUE(r.handed_over);
}

// An activation of a name no controller has: the active one used to hand
// over to nobody, and the watchdog tripped. Naming a peer it has heard, it
// hands over.
TEST(ControlAgent, TheActiveOneHandsOverOnlyToAControllerItKnows) {
  EXPECT_FALSE(run_agent("active", ControllerRole::kActive, {}, {request(1, ControlRequest::Action::kActivate, "nobody", 1010)})
                   .handed_over);
  EXPECT_TRUE(run_agent("active", ControllerRole::kActive, {status_of("standby", 5)},
                        {request(1, ControlRequest::Action::kActivate, "standby", 1010)})
                  .handed_over);
}

// A request for a sample 2^64 - 1 would have waited, and been scanned every
// millisecond, forever; a flood of requests would have grown the queue
// without bound. Both are refused and said.
TEST(ControlAgent, RequestsFarAheadOrBeyondTheQueueAreRefused) {
  const AgentRun far = run_agent("me", ControllerRole::kStandby, {},
                                 {request(1, ControlRequest::Action::kStandby, "me", ~uint64_t{0})});
  ASSERT_EQ(far.handled.size(), 1u);
  EXPECT_EQ(far.handled[0].result, "refused: at_seq is more than an hour ahead of the plant");
  std::deque<ControlRequest> flood;
  for (uint64_t id = 1; id <= 200; ++id) flood.push_back(request(id, ControlRequest::Action::kStandby, "me", 1000 + 60 * 5000));
  const AgentRun flooded = run_agent("me", ControllerRole::kStandby, {}, std::move(flood));
  ASSERT_EQ(flooded.handled.size(), 200u - 64u);  // 64 wait for their sample, a minute ahead
  for (const auto& h : flooded.handled) EXPECT_EQ(h.result, "refused: too many requests waiting for their sample");
}

}  // namespace
}  // namespace hilnet
