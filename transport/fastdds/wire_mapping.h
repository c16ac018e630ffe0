// Domain frames <-> generated wire types. Only transport/ sees the wire types.
#pragma once

#include "hilnet_types.h"
#include "transport/domain_types.h"

namespace hilnet::fastdds {

// Real-time safe (fixed-size copies).
void to_wire(const Measurement& in, wire::Measurement& out) noexcept;
void from_wire(const wire::Measurement& in, Measurement& out) noexcept;
void to_wire(const Command& in, wire::Command& out) noexcept;
void from_wire(const wire::Command& in, Command& out) noexcept;
void to_wire(const PlantStatus& in, wire::PlantStatus& out) noexcept;
void from_wire(const wire::PlantStatus& in, PlantStatus& out) noexcept;
void to_wire(const Telemetry& in, wire::Telemetry& out) noexcept;
void from_wire(const wire::Telemetry& in, Telemetry& out) noexcept;

// Not real-time safe (strings, sequences).
void to_wire(const PlantDescriptor& in, wire::PlantDescriptor& out);
void from_wire(const wire::PlantDescriptor& in, PlantDescriptor& out);
void to_wire(const ControllerStatus& in, wire::ControllerStatus& out);
void from_wire(const wire::ControllerStatus& in, ControllerStatus& out);
void to_wire(const ControlRequest& in, wire::ControlRequest& out);
// False when the request is malformed (unknown action or role).
bool from_wire(const wire::ControlRequest& in, ControlRequest& out);

}  // namespace hilnet::fastdds
