#include "run/endpoints.h"

#include "common/reference.h"
#include "transport/cyclonedds/cyclonedds_transport.h"

#include <stdexcept>

namespace hilnet {

PlantSide make_plant_side(const Scenario& s, const DdsOptions& dds, const PlantDescriptor& descriptor) {
  PlantSide side;
  switch (s.transport) {
    case TransportKind::kSocketCan: {
      can::NodeSet nodes = 0;
      for (const auto& slot : s.controllers) nodes |= 1u << slot.settings.controller_id;  // 1..kMaxNodes: the scenario checked
      auto c = can::make_plant_endpoint(s.can, descriptor, nodes);
      const ReferenceSettings reference = s.controller().reference;
      c->set_reference_for_log([reference](double t_s) { return reference_at(reference, t_s); });
      side.can = c.get();
      side.endpoint = std::move(c);
      break;
    }
    case TransportKind::kFastDds: side.endpoint = fastdds::make_plant_endpoint(dds); break;
    case TransportKind::kCycloneDds: side.endpoint = cyclonedds::make_plant_endpoint(dds); break;
  }
  return side;
}

std::unique_ptr<ControllerEndpoint> make_controller_side(const Scenario& s, const DdsOptions& dds,
                                                         const PlantDescriptor& expected, const ControllerSlot& slot) {
  switch (slot.transport) {
    case TransportKind::kSocketCan: return can::make_controller_endpoint(s.can, expected, slot.settings.controller_id, slot.name);
    case TransportKind::kFastDds: return fastdds::make_controller_endpoint(dds);
    case TransportKind::kCycloneDds: return cyclonedds::make_controller_endpoint(dds);
  }
  throw std::logic_error("unknown transport");
}

nlohmann::json can_bus_json(const can::BusStats& b) {
  return {{"frames", b.frames}, {"busy_s", b.busy_s}, {"observed_s", b.observed_s}, {"load", b.load},
          {"offered_load", b.offered_load}, {"overloaded", b.offered_load > 1.0}, {"max_wait_us", b.max_wait_s * 1e6},
          {"dropped_frames", b.dropped_frames}, {"corrupt_frames", b.corrupt_frames}, {"foreign_frames", b.foreign_frames},
          {"socket_overflows", b.socket_overflows}, {"requests_refused", b.requests_refused},
          {"injected", {{"drops", b.injected_drops}, {"corruptions", b.injected_corruptions}, {"heartbeats_withheld", b.heartbeats_withheld}}},
          {"timed_wake_lag_us", b.timed_wake_lag_s * 1e6}, {"timed_wakes", b.timed_wakes}, {"spun_deliveries", b.spun_deliveries},
          {"bus_off", {{"episodes", b.bus_off_episodes}, {"unsent_frames", b.bus_off_unsent}, {"unheard_frames", b.bus_off_unheard}}}};
}

}  // namespace hilnet
