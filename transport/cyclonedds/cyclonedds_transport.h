// Public entry to the Cyclone DDS backend (Debian's 0.10.2, C API); no DDS
// types leak out of transport/. It speaks RTPS with the Fast DDS backend:
// same topic names, type names and QoS, so either vendor's plant serves
// either vendor's controllers.
#pragma once

#include "transport/dds_options.h"
#include "transport/transport.h"

#include <memory>
#include <vector>
#include <string>

namespace hilnet::cyclonedds {

// Not real-time safe: create participants and entities; throw std::runtime_error
// with the reason when Cyclone refuses.
std::unique_ptr<PlantEndpoint> make_plant_endpoint(const DdsOptions& options);
std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const DdsOptions& options);
// read_only: no request writer (a monitor identity under security may not have one).
std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const DdsOptions& options, bool read_only = false);
// hilnet echo: a reader of one topic of the plant options.instance.
std::unique_ptr<TopicTap> make_topic_tap(const DdsOptions& options, TopicKind kind);

// The domain configuration every hilnet participant uses: UDP on 127.0.0.1
// only, no multicast, unicast discovery of the participant indices Fast DDS's
// loopback profile also probes; with shared_memory, iceoryx between local
// Cyclone processes as well (DdsOptions::data_sharing).
std::string loopback_config_xml(bool shared_memory);
// The same for a process on a host of its own (hosts:, dds.discovery:
// initial_peers): UDP on its address only, unicast discovery of the other
// hosts' addresses, no shared memory. The addresses are IPv4 already checked.
std::string host_config_xml(const std::string& address, const std::vector<std::string>& peers);

// Whether this build found Cyclone DDS's DDS-Security plugins.
bool security_plugins_found();

}  // namespace hilnet::cyclonedds
