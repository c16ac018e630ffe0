#include "run/endpoints.h"

#include "common/reference.h"
#include "transport/cyclonedds/cyclonedds_transport.h"

#include <stdexcept>

namespace hilnet {

PlantSide make_plant_side(const Scenario& s, const DdsOptions& dds, const PlantDescriptor& descriptor) {
  PlantSide side;
  switch (s.transport) {
    case TransportKind::kSocketCan: {
      auto c = can::make_plant_endpoint(s.can, descriptor);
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
    case TransportKind::kSocketCan: return can::make_controller_endpoint(s.can, expected, slot.settings.controller_id);
    case TransportKind::kFastDds: return fastdds::make_controller_endpoint(dds);
    case TransportKind::kCycloneDds: return cyclonedds::make_controller_endpoint(dds);
  }
  throw std::logic_error("unknown transport");
}

}  // namespace hilnet
