// Domain frames <-> Cyclone DDS's generated C types (idlc). Only transport/
// sees the wire types. Strings and sequences written out point into the
// domain frame (a write copies them); read in, they are copied out of the
// loaned sample.
#pragma once

#include "cyclonedds/hilnet_types.h"
#include "transport/domain_types.h"

#include <vector>

namespace hilnet::cyclonedds {

// Real-time safe (fixed-size copies).
void to_wire(const Measurement& in, hilnet_wire_Measurement& out) noexcept;
void from_wire(const hilnet_wire_Measurement& in, Measurement& out) noexcept;
void to_wire(const Command& in, hilnet_wire_Command& out) noexcept;
void from_wire(const hilnet_wire_Command& in, Command& out) noexcept;
void to_wire(const PlantStatus& in, hilnet_wire_PlantStatus& out) noexcept;
void from_wire(const hilnet_wire_PlantStatus& in, PlantStatus& out) noexcept;
void to_wire(const Telemetry& in, hilnet_wire_Telemetry& out) noexcept;
void from_wire(const hilnet_wire_Telemetry& in, Telemetry& out) noexcept;

// Not real-time safe. `channels` holds the sequences' elements while `out` is written.
void to_wire(const PlantDescriptor& in, hilnet_wire_PlantDescriptor& out,
             std::vector<hilnet_wire_ChannelDescriptor>& channels);
void from_wire(const hilnet_wire_PlantDescriptor& in, PlantDescriptor& out);
// `out` points into `in`: valid while it is.
void to_wire(const ControllerStatus& in, hilnet_wire_ControllerStatus& out);
void from_wire(const hilnet_wire_ControllerStatus& in, ControllerStatus& out);
void to_wire(const ControlRequest& in, hilnet_wire_ControlRequest& out);
// False when the request is malformed (unknown action or role).
bool from_wire(const hilnet_wire_ControlRequest& in, ControlRequest& out);

}  // namespace hilnet::cyclonedds
