// Which transport each side of a run gets, and with which options: one rule
// for the plant process and the controller processes. Not real-time safe.
#pragma once

#include "run/scenario.h"
#include "transport/fastdds/fastdds_transport.h"
#include "transport/socketcan/socketcan_transport.h"
#include "transport/transport.h"

#include <nlohmann/json.hpp>

#include <memory>

namespace hilnet {

struct PlantSide {
  std::unique_ptr<PlantEndpoint> endpoint;
  can::CanPlantEndpoint* can = nullptr;  // the same endpoint when on the bus (its bus statistics), else null
};

// The plant's endpoint: the bus (its frames' reference column from the
// scenario's reference) or the scenario's DDS vendor with `dds`.
PlantSide make_plant_side(const Scenario& s, const DdsOptions& dds, const PlantDescriptor& descriptor);

// A controller's endpoint, on its slot's transport: on the bus the descriptor frame is compact and the
// channels' scales come from `expected` (the DBC's job on a real bus).
// Throws SecurityRefused when its permissions keep it out.
std::unique_ptr<ControllerEndpoint> make_controller_side(const Scenario& s, const DdsOptions& dds,
                                                         const PlantDescriptor& expected, const ControllerSlot& slot);

// An endpoint's bus statistics as the plant's and the controllers' stats files write them.
nlohmann::json can_bus_json(const can::BusStats& b);

}  // namespace hilnet
