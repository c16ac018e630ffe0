// The CAN side's tools: the DBC file of hilnet's frame layout, generated from
// the plants' descriptors (idl/hilnet_can.dbc is its output, checked by a
// test), and `hilnet can-log`: a candump -L log decoded per a DBC, with the
// bus load the same traffic makes under hilnet's bus timing. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

// DBC text for the bearing (base ID 0x100) and the stepper (0x140), classical CAN.
std::string make_dbc();

struct CanLogOptions {
  std::string log_path;      // candump -L output
  std::string dbc_path;
  double bitrate_bps = 1e6;
  bool exact = false;        // exact bit stuffing (canbusload -e), else worst case (its default)
  std::string csv_path;      // optional: every frame decoded, one row each
};

// {"frames", "messages": {name: count}, "unknown_ids", "crc_errors", "bits",
//  "span_s", "load", "per_second": [{"t_s", "frames", "bits", "load"}]}.
nlohmann::json analyse_can_log(const CanLogOptions& o);

}  // namespace hilnet
