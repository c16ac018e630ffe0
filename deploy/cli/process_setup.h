// What plant_server and controller_client both do first: read the resolved run
// configuration hilnet wrote, and derive their Fast DDS options. Not real-time safe.
#pragma once

#include "deploy/cli/scenario.h"
#include "transport/fastdds/fastdds_transport.h"

#include <fstream>
#include <stdexcept>
#include <string>

namespace hilnet {

inline Scenario load_run_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  return parse_scenario(nlohmann::json::parse(in), path);
}

inline fastdds::FastDdsOptions dds_options(const Scenario& s, int domain) {
  fastdds::FastDdsOptions o;
  o.domain_id = domain;
  o.instance = s.instance;
  o.command_deadline_s = s.command_deadline_periods / s.sample_rate_hz;
  o.failover_command_qos = s.failover_command_qos;
  o.data_sharing = s.data_sharing;
  return o;
}

}  // namespace hilnet
