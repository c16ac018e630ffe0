// What the plant server reports about a run. Not real-time safe.
#pragma once

#include "plant_server/plant_session.h"
#include "plant_server/server_loop.h"

#include <nlohmann/json.hpp>

namespace hilnet {

// With the unit of every column of samples.csv (sample_units), which
// samples.mat carries for MATLAB.
nlohmann::json plant_stats_json(const PlantSession& session, const PlantDescriptor& d, const RealtimeLoopStats* realtime);

}  // namespace hilnet
