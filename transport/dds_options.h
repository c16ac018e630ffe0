// What a run asks of its DDS participants, whichever vendor's: the same QoS
// semantics on Fast DDS and Cyclone DDS (docs/architecture.md). Fields that
// only one backend reads say so.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace hilnet {

// How a loop thread learns that a sample arrived. kWait: the middleware's
// receive thread signals, the loop thread wakes and takes it (two thread
// wake-ups per hop). kListener: the receive thread hands the sample to the
// loop's handler and the answer is written from there (one wake-up per hop).
enum class DdsWake { kWait, kListener };

struct DdsOptions {
  int domain_id = 0;
  std::string instance = "bearing";   // topics are hilnet/<instance>/...
  // This host's configuration: a Fast DDS XML profile (empty: $HILNET_DDS_PROFILE,
  // else the shipped loopback profile), or a Cyclone DDS domain configuration
  // (empty: loopback, cyclonedds::loopback_config_xml).
  std::string profile_file;
  std::string profile_name = "hilnet_loopback";  // Fast DDS
  // Shared-memory delivery between local processes of one vendor: Fast DDS's
  // data-sharing, or Cyclone DDS over iceoryx (its broker must be running).
  bool data_sharing = false;
  DdsWake wake = DdsWake::kWait;
  bool failover_command_qos = false;  // EXCLUSIVE ownership + DEADLINE + MANUAL_BY_TOPIC on commands
  // Lockstep with more than one controller: every controller reads every
  // measurement in order (RELIABLE, KEEP_LAST with a deep queue; the plant's
  // writes never wait). A shadow or standby the plant does not wait for must
  // still see every sample, or its state, and the trajectory after it takes
  // over, depends on how the machine scheduled it. Real time, and lockstep's
  // lone controller (the plant re-sends until it answers): the newest only.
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

// The topics of one plant, hilnet/<instance>/<kind>: the same names on both
// vendors, or they would not meet.
enum class TopicKind { kMeasurement, kCommand, kDescriptor, kStatus, kControllerStatus, kControlRequest, kTelemetry };
constexpr int kTopicKinds = 7;

inline const char* topic_suffix(TopicKind kind) {
  switch (kind) {
    case TopicKind::kMeasurement: return "measurement";
    case TopicKind::kCommand: return "command";
    case TopicKind::kDescriptor: return "descriptor";
    case TopicKind::kStatus: return "status";
    case TopicKind::kControllerStatus: return "controller_status";
    case TopicKind::kControlRequest: return "control_request";
    case TopicKind::kTelemetry: return "telemetry";
  }
  return "?";
}

inline std::string topic_name(const std::string& instance, TopicKind kind) {
  return "hilnet/" + instance + "/" + topic_suffix(kind);
}

inline bool is_periodic(TopicKind kind) { return kind == TopicKind::kMeasurement || kind == TopicKind::kCommand; }

// Lockstep's measurements wait in a queue this long for a reader that lags
// (a shadow descheduled for a while). KEEP_LAST, not KEEP_ALL: a reader that
// never acknowledges (killed, stopped, a stranger's) must not hold the
// plant's writes back, which a full KEEP_ALL queue would, for the owner too.
// A reader that lags further loses the oldest; its loop counts them
// (samples_missed).
constexpr int32_t kEveryMeasurementQueue = 1024;
// A reader that missed a sample asks for it again on a heartbeat: a default
// of seconds would let a lagging shadow's gap outlive the queue.
constexpr double kEveryMeasurementHeartbeat_s = 0.002;
// A command reader keeps a few: with a standby publishing beside the owner, a
// depth of one loses the owner's sample now and then (seen as lockstep re-sends).
constexpr int32_t kCommandReaderDepth = 8;
// Requests keep a few in a row; descriptors a few too, so that one written
// after the plant's (a forgery the controller refuses) does not push the
// plant's own out of the reader's history.
constexpr int32_t kControlRequestDepth = 16;
constexpr int32_t kDescriptorReaderDepth = 8;
constexpr int32_t kTelemetryReaderDepth = 8;  // a scope takes them a few times a second

}  // namespace hilnet
