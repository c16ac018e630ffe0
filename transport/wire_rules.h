// What every backend's wire mapping checks the same way: counts within their
// arrays, enums within their range. One rule in one place for Fast DDS's and
// Cyclone DDS's generated types. Real-time safe.
#pragma once

#include "transport/domain_types.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace hilnet {

inline uint32_t bounded_count(uint32_t n, std::size_t max) noexcept {
  return static_cast<uint32_t>(std::min<std::size_t>(n, max));
}

// An unknown role reads as exiting: the safe reading of a status.
inline ControllerRole role_from_wire(uint32_t role) noexcept {
  return role <= static_cast<uint32_t>(ControllerRole::kExiting) ? static_cast<ControllerRole>(role)
                                                                 : ControllerRole::kExiting;
}

// False for an action no operator can send: the request is dropped.
inline bool action_from_wire(uint32_t action, ControlRequest::Action& out) noexcept {
  if (action > static_cast<uint32_t>(ControlRequest::Action::kSet)) return false;
  out = static_cast<ControlRequest::Action>(action);
  return true;
}

}  // namespace hilnet
