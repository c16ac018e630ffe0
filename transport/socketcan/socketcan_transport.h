// The SocketCAN backend of the Transport interface: CAN_RAW sockets, classical
// CAN or CAN FD, a receive filter on the plant's 64 IDs, kernel receive
// timestamps, and the bus's timing emulated on receive (BusModel). One
// controller per plant: ownership, operator requests and controller statuses
// are Fast DDS features and do nothing here. Not real-time safe unless the
// Transport interface says so.
#pragma once

#include "transport/socketcan/can_settings.h"
#include "transport/transport.h"

#include <functional>
#include <memory>
#include <string>

namespace hilnet::can {

// Whether this kernel has SocketCAN (socket(AF_CAN) works); why not otherwise.
bool socketcan_available(std::string* why);

// What the bus carried, as this endpoint's model of it saw it.
struct BusStats {
  uint64_t frames = 0;
  double busy_s = 0.0, observed_s = 0.0;
  double load = 0.0;                    // busy / observed
  double offered_load = 0.0;            // what the senders asked of the bus over the span they sent in
  double max_wait_s = 0.0;              // longest a frame waited for the bus
  uint64_t dropped_frames = 0;          // the model's queue or the socket was full
  uint64_t corrupt_frames = 0;          // CRC or length wrong
};

class CanPlantEndpoint : public PlantEndpoint {
 public:
  virtual BusStats bus_stats() const = 0;
  // The reference is not on the wire (8 bytes hold the loop's data only);
  // for the plant's log it is recomputed from the scenario at the sample's
  // time. Set before the loop; called from it (must not allocate).
  virtual void set_reference_for_log(std::function<double(double t_s)> reference) = 0;
};

// Throws std::runtime_error naming the interface or the layout problem.
std::unique_ptr<CanPlantEndpoint> make_plant_endpoint(const CanSettings& s, const PlantDescriptor& d);
// `local` is the descriptor the controller's configuration implies; the
// plant's descriptor frame must agree with it (kind, channel counts, rate).
std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const CanSettings& s, const PlantDescriptor& local,
                                                             uint32_t controller_id);

}  // namespace hilnet::can
