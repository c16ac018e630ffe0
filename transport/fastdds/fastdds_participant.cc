#include "transport/fastdds/fastdds_participant.h"

#include "common/realtime_thread.h"
#include "transport/security_files.h"
#include "hilnet_typesPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace hilnet::fastdds {

namespace {

eprosima::fastrtps::Duration_t duration(double seconds) {
  const double whole = std::floor(seconds);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(whole),
                                        static_cast<uint32_t>((seconds - whole) * 1e9));
}



// Periodic topics: BEST_EFFORT, KEEP_LAST 1, VOLATILE (lockstep's
// measurements: RELIABLE, KEEP_LAST kEveryMeasurementQueue). Descriptor and status:
// RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, so a late joiner still gets them.
// Controller statuses (one instance per controller, keyed by name) and
// operator requests: RELIABLE, VOLATILE; requests keep a few in a row.
// Telemetry: BEST_EFFORT, VOLATILE; a reader keeps a few messages.
template <typename Qos>
void common_qos(Qos& q, TopicKind kind, const DdsOptions& o) {
  if (!o.data_sharing) q.data_sharing().off();
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kind == TopicKind::kControlRequest ? kControlRequestDepth
                      : kind == TopicKind::kDescriptor  ? kDescriptorReaderDepth
                                                        : 1;
  if (kind == TopicKind::kMeasurement && o.every_measurement) {
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    q.history().depth = kEveryMeasurementQueue;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples = kEveryMeasurementQueue;
    q.resource_limits().max_samples_per_instance = kEveryMeasurementQueue;
  } else if (is_periodic(kind)) {
    q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  } else if (kind == TopicKind::kTelemetry) {
    q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  } else if (kind == TopicKind::kControllerStatus || kind == TopicKind::kControlRequest) {
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  } else {
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  }
}

// Commands with failover QoS: EXCLUSIVE ownership, DEADLINE and MANUAL_BY_TOPIC
// liveliness (AUTOMATIC does not report a dead writer on Fast DDS 2.9.1). On
// Fast DDS 2.9 the DEADLINE alone costs 60-100 us a sample here (its timer is
// re-armed on every sample) and the liveliness about 40 us more, so by default
// commands are plain best effort and the plant arbitrates between controllers
// by the strength each command carries (docs/architecture.md).
template <typename Qos>
void command_qos(Qos& q, const DdsOptions& o) {
  if (!o.failover_command_qos) return;
  q.ownership().kind = dds::EXCLUSIVE_OWNERSHIP_QOS;
  q.deadline().period = duration(o.command_deadline_s);
  q.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(o.liveliness_lease_s);
}

std::once_flag g_profiles_loaded;

// Fast DDS 2.9 reports a failed authentication to the participant's listener,
// but remote permissions that fail to verify (signed by another CA) only to
// its log: a consumer of the log counts those. The log is the process's, so
// is the count.
std::atomic<uint64_t> g_permission_refusals{0};
std::once_flag g_log_watched;

class PermissionRefusalLog final : public eprosima::fastdds::dds::LogConsumer {
 public:
  void Consume(const eprosima::fastdds::dds::Log::Entry& e) override {
    if (e.kind != eprosima::fastdds::dds::Log::Kind::Error || e.context.category == nullptr ||
        std::strcmp(e.context.category, "SECURITY") != 0) {
      return;
    }
    if (e.message.rfind("Error validating remote permissions", 0) == 0) g_permission_refusals.fetch_add(1);
  }
};

}  // namespace

std::string default_profile_file() {
  if (const char* env = std::getenv("HILNET_DDS_PROFILE"); env != nullptr && *env != '\0') return env;
  return HILNET_DEFAULT_DDS_PROFILE;
}

Participant::Participant(const DdsOptions& options, const std::string& role) : options_(options) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const std::string profile = options.profile_file.empty() ? default_profile_file() : options.profile_file;
  bool loaded = true;
  std::call_once(g_profiles_loaded, [&] {
    loaded = factory->load_XML_profiles_file(profile) == ReturnCode_t::RETCODE_OK;
  });
  if (!loaded) throw std::runtime_error("cannot load DDS profile file " + profile);

  dds::DomainParticipantQos pqos;
  if (factory->get_participant_qos_from_profile(options.profile_name, pqos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile '" + options.profile_name + "' not found in " + profile);
  }
  pqos.name("hilnet_" + role + "_" + options.instance);
  if (!options.security_dir.empty()) {
    verify_security_files(options.security_dir, options.identity);  // fail closed, naming the file
    std::call_once(g_log_watched, [] {
      eprosima::fastdds::dds::Log::RegisterConsumer(std::make_unique<PermissionRefusalLog>());
    });
    const std::string d = "file://" + options.security_dir + "/";
    auto& p = pqos.properties().properties();
    p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", d + "ca.cert.pem");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", d + options.identity + ".cert.pem");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", d + options.identity + ".key.pem");
    p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", d + "ca.cert.pem");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", d + "governance.p7s");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", d + options.identity + ".permissions.p7s");
    p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  // The mask keeps data callbacks on the readers; authentication reports come regardless.
  participant_ = factory->create_participant(options.domain_id, pqos, &watch_, dds::StatusMask::none());
  if (participant_ == nullptr && !options.security_dir.empty()) {
    // The files verified above; most likely the permissions refuse.
    throw SecurityRefused("DDS-Security refused identity '" + options.identity + "' on domain " +
                          std::to_string(options.domain_id) +
                          " (its permissions grant nothing there, or Fast DDS refused its files: see its lines above)");
  }
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant on domain " + std::to_string(options.domain_id));
  }
  measurement_type_.reset(new wire::MeasurementPubSubType());
  command_type_.reset(new wire::CommandPubSubType());
  descriptor_type_.reset(new wire::PlantDescriptorPubSubType());
  status_type_.reset(new wire::PlantStatusPubSubType());
  controller_status_type_.reset(new wire::ControllerStatusPubSubType());
  control_request_type_.reset(new wire::ControlRequestPubSubType());
  telemetry_type_.reset(new wire::TelemetryPubSubType());
  for (auto* t : {&measurement_type_, &command_type_, &descriptor_type_, &status_type_, &controller_status_type_,
                  &control_request_type_, &telemetry_type_}) {
    t->register_type(participant_);
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("cannot create DDS publisher/subscriber");
}

void SecurityWatch::onParticipantAuthentication(dds::DomainParticipant*,
                                                eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) {
    refused_.fetch_add(1, std::memory_order_relaxed);
  }
}

uint64_t Participant::participants_refused() const {
  if (options_.security_dir.empty()) return 0;
  eprosima::fastdds::dds::Log::Flush();  // the log is written on a thread of its own
  return watch_.refused() + g_permission_refusals.load();
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  // Fast DDS 2.9.1 can hang deleting a reliable writer that still holds
  // samples a dead reader never acknowledged: its periodic heartbeat, walking
  // the history for gaps while the deletion empties it, spins holding the
  // writer's lock (seen in 3 runs of 29 here: lockstep, a shadow SIGKILLed,
  // gdb in RTPSGapBuilder::add). Emptied first, under that lock, there is
  // nothing for either to walk.
  std::vector<dds::DataWriter*> writers;
  if (publisher_ != nullptr && publisher_->get_datawriters(writers)) {
    for (dds::DataWriter* w : writers) {
      size_t removed = 0;
      if (w->get_qos().reliability().kind == dds::RELIABLE_RELIABILITY_QOS) w->clear_history(&removed);
    }
  }
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* Participant::topic(TopicKind kind) {
  auto& slot = topics_[static_cast<int>(kind)];
  if (slot != nullptr) return slot;
  const dds::TypeSupport* type = nullptr;
  switch (kind) {
    case TopicKind::kMeasurement: type = &measurement_type_; break;
    case TopicKind::kCommand: type = &command_type_; break;
    case TopicKind::kDescriptor: type = &descriptor_type_; break;
    case TopicKind::kStatus: type = &status_type_; break;
    case TopicKind::kControllerStatus: type = &controller_status_type_; break;
    case TopicKind::kControlRequest: type = &control_request_type_; break;
    case TopicKind::kTelemetry: type = &telemetry_type_; break;
  }
  const std::string name = topic_name(kind);
  slot = participant_->create_topic(name, type->get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (slot == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  return slot;
}

std::string Participant::topic_name(TopicKind kind) const { return hilnet::topic_name(options_.instance, kind); }

void Participant::refused(const char* what, TopicKind kind) const {
  const std::string topic = topic_name(kind);
  if (!options_.security_dir.empty()) {
    throw SecurityRefused("DDS-Security: identity '" + options_.identity + "' may not " + what + " " + topic);
  }
  throw std::runtime_error(std::string("cannot ") + what + " " + topic);
}

dds::DataWriter* Participant::create_writer(TopicKind kind) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  common_qos(q, kind, options_);
  q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  if (kind == TopicKind::kMeasurement && options_.every_measurement) {
    q.reliable_writer_qos().times.heartbeatPeriod = duration(kEveryMeasurementHeartbeat_s);
  }
  if (kind == TopicKind::kCommand) {
    command_qos(q, options_);
    if (options_.failover_command_qos) q.ownership_strength().value = options_.ownership_strength;
  }
  dds::DataWriter* w = publisher_->create_datawriter(topic(kind), q);
  if (w == nullptr) refused("publish", kind);
  return w;
}

dds::DataReader* Participant::create_reader(TopicKind kind, DataSignal* signal) { return create_reader_as(kind, options_, signal); }

dds::DataReader* Participant::create_reader_as(TopicKind kind, const DdsOptions& qos_of, DataSignal* signal) {
  SignalOnData* listener = nullptr;
  if (signal != nullptr) listener = listeners_.emplace_back(std::make_unique<SignalOnData>(*signal)).get();
  return create_reader(kind, static_cast<dds::DataReaderListener*>(listener), qos_of);
}

dds::DataReader* Participant::create_reader(TopicKind kind, dds::DataReaderListener* listener) {
  return create_reader(kind, listener, options_);
}

dds::DataReader* Participant::create_reader(TopicKind kind, dds::DataReaderListener* listener, const DdsOptions& o) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  common_qos(q, kind, o);
  if (kind == TopicKind::kCommand) {
    command_qos(q, o);
    q.history().depth = kCommandReaderDepth;
  }
  if (kind == TopicKind::kTelemetry) q.history().depth = kTelemetryReaderDepth;
  if (kind == TopicKind::kMeasurement && o.every_measurement) {
    q.reliable_reader_qos().times.heartbeatResponseDelay = duration(0.0);  // acknowledge at once
  }
  dds::DataReader* r = subscriber_->create_datareader(
      topic(kind), q, listener, listener != nullptr ? dds::StatusMask::data_available() : dds::StatusMask::none());
  if (r == nullptr) refused("read", kind);
  return r;
}

void Participant::set_ownership_strength(dds::DataWriter* writer, uint32_t strength) {
  dds::DataWriterQos q = writer->get_qos();
  q.ownership_strength().value = strength;
  if (writer->set_qos(q) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS refused ownership strength " + std::to_string(strength));
  }
}

}  // namespace hilnet::fastdds
