#include "run/endpoints.h"

#include "common/reference.h"

namespace hilnet {

PlantSide make_plant_side(const Scenario& s, const fastdds::FastDdsOptions& dds, const PlantDescriptor& descriptor) {
  PlantSide side;
  if (s.transport == TransportKind::kSocketCan) {
    auto c = can::make_plant_endpoint(s.can, descriptor);
    const ReferenceSettings reference = s.controller().reference;
    c->set_reference_for_log([reference](double t_s) { return reference_at(reference, t_s); });
    side.can = c.get();
    side.endpoint = std::move(c);
  } else {
    side.endpoint = fastdds::make_plant_endpoint(dds);
  }
  return side;
}

std::unique_ptr<ControllerEndpoint> make_controller_side(const Scenario& s, const fastdds::FastDdsOptions& dds,
                                                         const PlantDescriptor& expected, uint32_t controller_id) {
  if (s.transport == TransportKind::kSocketCan) return can::make_controller_endpoint(s.can, expected, controller_id);
  return fastdds::make_controller_endpoint(dds);
}

}  // namespace hilnet
