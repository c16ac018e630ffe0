// Public entry to the Fast DDS backend; no DDS types leak out of transport/.
#pragma once

#include "transport/dds_options.h"
#include "transport/transport.h"

#include <memory>
#include <string>

namespace hilnet::fastdds {

// Not real-time safe: create participants and entities; throw std::runtime_error
// with the reason when Fast DDS refuses (SecurityRefused for permissions).
std::unique_ptr<PlantEndpoint> make_plant_endpoint(const DdsOptions& options);
std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const DdsOptions& options);
// read_only: no request writer (a monitor identity under security may not have one).
std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const DdsOptions& options, bool read_only = false);
// hilnet echo: a reader of one topic of the plant options.instance.
std::unique_ptr<TopicTap> make_topic_tap(const DdsOptions& options, TopicKind kind);

std::string default_profile_file();

}  // namespace hilnet::fastdds
