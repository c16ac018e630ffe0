// Public entry to the Fast DDS backend; no DDS types leak out of transport/.
#pragma once

#include "transport/transport.h"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace hilnet::fastdds {

struct FastDdsOptions {
  int domain_id = 0;
  std::string instance = "bearing";   // topics are hilnet/<instance>/...
  std::string profile_file;           // empty: $HILNET_DDS_PROFILE, else the shipped loopback profile
  std::string profile_name = "hilnet_loopback";
  bool data_sharing = false;          // Fast DDS data-sharing delivery between local processes (shared memory)
  bool failover_command_qos = false;  // EXCLUSIVE ownership + DEADLINE + MANUAL_BY_TOPIC on commands
  // Lockstep: every controller reads every measurement in order (RELIABLE,
  // KEEP_LAST with a deep queue; the plant's writes never wait). A shadow or
  // standby the plant does not wait for must still see every sample, or its
  // state, and the trajectory after it takes over, depends on how the
  // machine scheduled it. Real time: the newest only.
  bool every_measurement = false;
  uint32_t ownership_strength = 10;   // with failover QoS: this controller's strength
  double command_deadline_s = 0.001;  // DEADLINE of the command topic (a few periods)
  double liveliness_lease_s = 0.5;    // MANUAL_BY_TOPIC lease of the command writer
  // DDS-Security (PKI-DH, access control by signed permissions): a directory
  // made by deploy/security/make_ca.sh and make_identity.sh, and the identity
  // to use from it. Empty: no security.
  std::string security_dir;
  std::string identity;
};

// With security on, what the identity's signed permissions do not allow:
// joining the domain, or publishing or reading one topic.
class SecurityRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Not real-time safe: create participants and entities; throw std::runtime_error
// with the reason when Fast DDS refuses (SecurityRefused for permissions).
std::unique_ptr<PlantEndpoint> make_plant_endpoint(const FastDdsOptions& options);
std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const FastDdsOptions& options);
std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const FastDdsOptions& options);

std::string default_profile_file();

}  // namespace hilnet::fastdds
