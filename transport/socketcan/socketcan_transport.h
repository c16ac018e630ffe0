// The SocketCAN backend of the Transport interface: CAN_RAW sockets, classical
// CAN or CAN FD, a receive filter on the plant's 64 IDs, kernel receive
// timestamps, the bus's timing emulated on receive (BusModel) and its faults
// injected on send (CanFaults). One plant and up to kMaxNodes controller
// nodes share the bus: each node sends its commands under its own ID with its
// ownership strength, the plant says whose it applies (its status frame), and
// the nodes' heartbeats and management frames (hilnet control) stand for
// DDS's controller statuses and requests. Not real-time safe unless the
// Transport interface says so.
#pragma once

#include "transport/socketcan/can_frame_layout.h"
#include "transport/socketcan/can_settings.h"
#include "transport/transport.h"

#include <array>
#include <functional>
#include <memory>
#include <string>

namespace hilnet::can {

// Whether this kernel has SocketCAN (socket(AF_CAN) works); why not otherwise.
bool socketcan_available(std::string* why);

// What the bus carried, as this endpoint's model of it saw it, and what its
// fault injection did to the frames this endpoint sent.
struct BusStats {
  uint64_t frames = 0;
  double busy_s = 0.0, observed_s = 0.0;
  double load = 0.0;                    // busy / observed
  double offered_load = 0.0;            // what the senders asked of the bus over the span they sent in
  double max_wait_s = 0.0;              // longest a frame waited for the bus
  uint64_t dropped_frames = 0;          // the model's queue was full (or the frame gave way there to a lower ID), or a send failed
  uint64_t socket_overflows = 0;        // frames the kernel dropped because the socket was full (SO_RXQ_OVFL)
  uint64_t corrupt_frames = 0;          // received with a wrong CRC or length: rejected
  uint64_t foreign_frames = 0;          // an ID of the range no one uses, or from a node the run does not configure: ignored (the plant's)
  uint64_t requests_refused = 0;        // management frames past the rate limit (a controller's)
  uint64_t injected_drops = 0;          // frames this endpoint sent that the fault injection lost
  uint64_t injected_corruptions = 0;    // ... that it corrupted
  uint64_t bus_off_unsent = 0;          // frames not sent while this node was bus-off
  uint64_t bus_off_unheard = 0;         // frames not heard while this node was bus-off
  uint64_t bus_off_episodes = 0;
  uint64_t heartbeats_withheld = 0;     // heartbeats this controller's agent did not send (CanFaults::heartbeat_loss)
  double timed_wake_lag_s = 0.0;        // how late this endpoint's timed waits returned (learnt; it wakes that early)
  uint64_t timed_wakes = 0, spun_deliveries = 0;
};

// Per controller node, as the plant heard it (index = node id).
struct NodeStats {
  uint64_t commands = 0;              // valid command frames
  uint64_t heartbeats = 0;
  double max_heartbeat_gap_s = 0.0;   // longest silence between two heartbeats
  uint64_t heartbeat_losses = 0;      // times the heartbeat consumer took the node for failed
  uint64_t commands_without_heartbeat = 0;  // its commands then, not applied
};

class CanPlantEndpoint : public PlantEndpoint {
 public:
  virtual BusStats bus_stats() const = 0;
  virtual std::array<NodeStats, kMaxNodes + 1> node_stats() const = 0;
  // The reference is not on the wire (8 bytes hold the loop's data only);
  // for the plant's log it is recomputed from the scenario at the sample's
  // time. Set before the loop; called from it (must not allocate).
  virtual void set_reference_for_log(std::function<double(double t_s)> reference) = 0;
};

class CanControllerEndpoint : public ControllerEndpoint {
 public:
  virtual BusStats bus_stats() const = 0;
};

// A management sender on the bus: hilnet control's activate, standby, shadow
// and exit as NMT-like frames, the nodes' heartbeats as their statuses. A
// frame is not acknowledged (nor is CANopen's NMT): the target's heartbeat
// shows its new role.
class CanOperatorEndpoint : public OperatorEndpoint {
 public:
  // The node whose commands the plant applies, as its status frame said up
  // to the last take_controller_status; false before one came.
  virtual bool applied_node(uint32_t& node) = 0;
};

// The nodes the run configures (bit n: node n): the plant takes commands,
// hellos and heartbeats from these only, and counts the rest as foreign.
using NodeSet = uint32_t;

// Throws std::runtime_error naming the interface or the layout problem.
std::unique_ptr<CanPlantEndpoint> make_plant_endpoint(const CanSettings& s, const PlantDescriptor& d, NodeSet nodes);
// `local` is the descriptor the controller's configuration implies; the
// plant's descriptor frame must agree with it (channel counts, layout version).
// controller_id is the node (1..kMaxNodes); `name` is how requests name it.
std::unique_ptr<CanControllerEndpoint> make_controller_endpoint(const CanSettings& s, const PlantDescriptor& local,
                                                                uint32_t controller_id, const std::string& name);
// names[n]: the controller that is node n (requests and statuses name
// controllers; the bus carries node ids); empty: node_name(n).
std::unique_ptr<CanOperatorEndpoint> make_operator_endpoint(const CanSettings& s, const PlantDescriptor& d,
                                                            const std::array<std::string, kMaxNodes + 1>& names);

}  // namespace hilnet::can
