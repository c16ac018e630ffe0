#include "transport/cyclonedds/cyclonedds_participant.h"

#include "transport/security_files.h"

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace hilnet::cyclonedds {

namespace {


const dds_topic_descriptor_t* descriptor_of(TopicKind kind) {
  switch (kind) {
    case TopicKind::kMeasurement: return &hilnet_wire_Measurement_desc;
    case TopicKind::kCommand: return &hilnet_wire_Command_desc;
    case TopicKind::kDescriptor: return &hilnet_wire_PlantDescriptor_desc;
    case TopicKind::kStatus: return &hilnet_wire_PlantStatus_desc;
    case TopicKind::kControllerStatus: return &hilnet_wire_ControllerStatus_desc;
    case TopicKind::kControlRequest: return &hilnet_wire_ControlRequest_desc;
    case TopicKind::kTelemetry: return &hilnet_wire_Telemetry_desc;
  }
  return nullptr;
}


dds_duration_t duration(double seconds) { return static_cast<dds_duration_t>(std::llround(seconds * 1e9)); }

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

// The Fast DDS backend's QoS, policy for policy (fastdds_participant.cc,
// common_qos and command_qos), with XCDR1 stated: Fast DDS 2.9 reads no XCDR2.
Qos qos_for(TopicKind kind, const DdsOptions& o, bool reader) {
  Qos q(dds_create_qos());
  dds_qset_data_representation(q.get(), 1, std::array<dds_data_representation_id_t, 1>{DDS_DATA_REPRESENTATION_XCDR1}.data());
  int32_t depth = 1;
  if (kind == TopicKind::kControlRequest) depth = kControlRequestDepth;
  if (kind == TopicKind::kDescriptor) depth = kDescriptorReaderDepth;
  if (kind == TopicKind::kCommand && reader) depth = kCommandReaderDepth;
  if (kind == TopicKind::kTelemetry && reader) depth = kTelemetryReaderDepth;
  if (kind == TopicKind::kMeasurement && o.every_measurement) {
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, duration(1.0));
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
    depth = kEveryMeasurementQueue;
    dds_qset_resource_limits(q.get(), kEveryMeasurementQueue, 1, kEveryMeasurementQueue);
  } else if (is_periodic(kind) || kind == TopicKind::kTelemetry) {
    dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  } else if (kind == TopicKind::kControllerStatus || kind == TopicKind::kControlRequest) {
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, duration(1.0));
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  } else {
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, duration(1.0));
    dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
  const bool deep_queue = kind == TopicKind::kMeasurement && o.every_measurement;
  if (o.data_sharing && (!is_periodic(kind) || deep_queue)) {
    // Only the fixed-size periodic topics go over iceoryx, and not lockstep's
    // every-measurement queue (deeper than an iceoryx queue: Cyclone would
    // shorten it, and a dropped sample breaks determinism). Cyclone 0.10.2 with
    // iceoryx 2.0.3 does not wake a late-joining reader for a transient-local
    // writer's history (cyclonedds#1584, iceoryx#1923: the descriptor never
    // arrives) and crashes writing a keyed string into shared memory (the
    // controller status). Cyclone puts a topic on shared memory only when
    // ignorelocal is NONE; no participant reads its own non-periodic topics,
    // so ignoring them within one participant changes nothing else.
    dds_qset_ignorelocal(q.get(), DDS_IGNORELOCAL_PARTICIPANT);
  }
  if (kind == TopicKind::kCommand && o.failover_command_qos) {
    dds_qset_ownership(q.get(), DDS_OWNERSHIP_EXCLUSIVE);
    dds_qset_deadline(q.get(), duration(o.command_deadline_s));
    dds_qset_liveliness(q.get(), DDS_LIVELINESS_MANUAL_BY_TOPIC, duration(o.liveliness_lease_s));
    if (!reader) dds_qset_ownership_strength(q.get(), static_cast<int32_t>(o.ownership_strength));
  }
  return q;
}

// A domain is made once per process with hilnet's configuration and lives
// while a participant of this process uses it.
std::mutex g_domains_mutex;
std::map<int, std::pair<dds_entity_t, int>> g_domains;  // id -> (domain, users)

void use_domain(const DdsOptions& o) {
  std::lock_guard lock(g_domains_mutex);
  auto& [domain, users] = g_domains[o.domain_id];
  if (users++ > 0) return;
  // A host's own configuration (hilnet run writes it beside the run), else loopback.
  std::string xml = loopback_config_xml(o.data_sharing);
  if (!o.profile_file.empty()) {
    std::ifstream in(o.profile_file);
    if (!in) throw std::runtime_error("Cyclone DDS: cannot read its configuration " + o.profile_file);
    xml.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  domain = dds_create_domain(static_cast<dds_domainid_t>(o.domain_id), xml.c_str());
  if (domain < 0) {
    users = 0;
    throw std::runtime_error("Cyclone DDS: cannot create domain " + std::to_string(o.domain_id) + ": " +
                             dds_strretcode(domain));
  }
}

void release_domain(int id) {
  std::lock_guard lock(g_domains_mutex);
  auto it = g_domains.find(id);
  if (it == g_domains.end() || --it->second.second > 0) return;
  dds_delete(it->second.first);
  g_domains.erase(it);
}

void notify_signal(dds_entity_t, void* arg) { static_cast<DataSignal*>(arg)->notify(); }

}  // namespace

bool security_plugins_found() { return HILNET_CYCLONE_SECURITY_DIR[0] != '\0'; }

namespace {

// The builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) on the same
// artefacts as Fast DDS's (deploy/security): Cyclone takes them as participant
// QoS properties, the plugins by path.
void set_security(dds_qos_t* q, const DdsOptions& o) {
  const std::string plugins = HILNET_CYCLONE_SECURITY_DIR;
  if (!security_plugins_found()) {  // refused at load already; a hand-written run_config.json too
    throw std::runtime_error("security: Cyclone DDS's security plugins (libdds_security_auth.so) were not found when "
                             "hilnet was built; a secured run needs them or transport: fastdds");
  }
  struct Plugin {
    const char* key;
    const char* library;
    const char* init;
    const char* finalize;
  };
  for (const Plugin& p : {Plugin{"auth", "libdds_security_auth.so", "init_authentication", "finalize_authentication"},
                          Plugin{"access", "libdds_security_ac.so", "init_access_control", "finalize_access_control"},
                          Plugin{"crypto", "libdds_security_crypto.so", "init_crypto", "finalize_crypto"}}) {
    const std::string prefix = std::string("dds.sec.") + p.key + ".library.";
    dds_qset_prop(q, (prefix + "path").c_str(), (plugins + "/" + p.library).c_str());
    dds_qset_prop(q, (prefix + "init").c_str(), p.init);
    dds_qset_prop(q, (prefix + "finalize").c_str(), p.finalize);
  }
  const std::string d = "file:" + o.security_dir + "/";
  dds_qset_prop(q, "dds.sec.auth.identity_ca", (d + "ca.cert.pem").c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", (d + o.identity + ".cert.pem").c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", (d + o.identity + ".key.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca", (d + "ca.cert.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.governance", (d + "governance.p7s").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", (d + o.identity + ".permissions.p7s").c_str());
}

}  // namespace

namespace {
std::string config_xml(const std::string& address, const std::vector<std::string>& peers, bool shared_memory) {
  std::string xml =
      "<CycloneDDS><Domain Id=\"any\">"
      "<General><Interfaces><NetworkInterface address=\"" + address + "\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast></General>"
      // Fast DDS's loopback profile probes 64 participant ids on 127.0.0.1;
      // so does this, on the same standard ports, so the two find each other.
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>63</MaxAutoParticipantIndex><Peers>";
  for (const std::string& peer : peers) xml += "<Peer address=\"" + peer + "\"/>";
  xml += "</Peers></Discovery>"
         "<Internal><HeartbeatInterval>" +
         std::to_string(static_cast<int>(kEveryMeasurementHeartbeat_s * 1000)) + "ms</HeartbeatInterval></Internal>";
  // Between local Cyclone processes, over iceoryx: the run starts the broker
  // (iox-roudi) before any participant (deploy/cli/iceoryx_broker.h).
  if (shared_memory) xml += "<SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel></SharedMemory>";
  xml += "</Domain></CycloneDDS>";
  return xml;
}
}  // namespace

std::string loopback_config_xml(bool shared_memory) { return config_xml("127.0.0.1", {"127.0.0.1"}, shared_memory); }

std::string host_config_xml(const std::string& address, const std::vector<std::string>& peers) {
  return config_xml(address, peers, false);
}

dds_entity_t checked(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("Cyclone DDS: cannot " + what + ": " + dds_strretcode(e));
  return e;
}

Participant::Participant(const DdsOptions& options, const std::string& role) : options_(options) {
  Qos pq(dds_create_qos());
  if (!options.security_dir.empty()) {
    verify_security_files(options.security_dir, options.identity);  // fail closed, naming the file
    set_security(pq.get(), options);
  }
  use_domain(options);
  const std::string name = "hilnet_" + role + "_" + options.instance;
  dds_qset_entity_name(pq.get(), name.c_str());
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(options.domain_id), pq.get(), nullptr);
  if (participant_ < 0) {
    release_domain(options.domain_id);
    if (!options.security_dir.empty()) {
      // The files verified above; most likely the permissions refuse.
      throw SecurityRefused("DDS-Security refused identity '" + options.identity + "' on domain " +
                            std::to_string(options.domain_id) +
                            " (its permissions grant nothing there, or Cyclone DDS refused its files: see its lines above)");
    }
    checked(participant_, "create a participant on domain " + std::to_string(options.domain_id));
  }
}

Participant::~Participant() {
  dds_delete(participant_);
  release_domain(options_.domain_id);
}

dds_entity_t Participant::topic(TopicKind kind) {
  dds_entity_t& slot = topics_[static_cast<int>(kind)];
  if (slot > 0) return slot;
  const std::string name = topic_name(kind);
  slot = checked(dds_create_topic(participant_, descriptor_of(kind), name.c_str(), nullptr, nullptr),
                 "create topic " + name);
  return slot;
}

std::string Participant::topic_name(TopicKind kind) const { return hilnet::topic_name(options_.instance, kind); }

dds_entity_t Participant::permitted(dds_entity_t e, const std::string& what) const {
  if (e == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {  // as Fast DDS's participant reports it
    throw SecurityRefused("DDS-Security: identity '" + options_.identity + "' may not " + what);
  }
  return checked(e, what);
}

dds_entity_t Participant::create_writer(TopicKind kind) {
  Qos q = qos_for(kind, options_, false);
  return permitted(dds_create_writer(participant_, topic(kind), q.get(), nullptr), "publish " + topic_name(kind));
}

dds_entity_t Participant::create_reader(TopicKind kind, DataSignal* signal) { return create_reader_as(kind, options_, signal); }

dds_entity_t Participant::create_reader_as(TopicKind kind, const DdsOptions& qos_of, DataSignal* signal) {
  return signal != nullptr ? create_reader(kind, qos_of, notify_signal, signal) : create_reader(kind, qos_of, nullptr, nullptr);
}

dds_entity_t Participant::create_reader(TopicKind kind, dds_on_data_available_fn on_data, void* arg) {
  return create_reader(kind, options_, on_data, arg);
}

dds_entity_t Participant::create_reader(TopicKind kind, const DdsOptions& qos_of, dds_on_data_available_fn on_data, void* arg) {
  Qos q = qos_for(kind, qos_of, true);
  dds_listener_t* listener = nullptr;
  if (on_data != nullptr) {
    listener = dds_create_listener(arg);
    dds_lset_data_available(listener, on_data);
  }
  const dds_entity_t r = dds_create_reader(participant_, topic(kind), q.get(), listener);
  if (listener != nullptr) dds_delete_listener(listener);  // the reader keeps its own copy
  return permitted(r, "read " + topic_name(kind));
}

bool writer_participant(dds_entity_t reader, dds_instance_handle_t writer, dds_guid_t& participant) {
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer);
  if (e == nullptr) return false;
  participant = e->participant_key;
  dds_builtintopic_free_endpoint(e);
  return true;
}

}  // namespace hilnet::cyclonedds
