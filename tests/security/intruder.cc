// hilnet_intruder: an attacker on a plant's DDS domain, for the security
// tests (tests/integration/security_test.cc). It builds its own participant
// with the Fast DDS API, as an attacker would, so none of hilnet's own checks
// of its security files apply to it: it can join with no security at all,
// with an identity the run's CA issued, or with permissions it signed itself.
// It tries one attack for --duration seconds and writes what happened as JSON.
//
//   hilnet_intruder --domain N --instance bearing --attack status|measurement|descriptor|command
//                   [--identity-ca F --cert F --key F --permissions-ca F --governance F --permissions F]
//                   [--duration S] [--wait-match S] [--controller-id N] --out FILE.json
#include "hilnet_typesPubSubTypes.h"
#include "transport/fastdds/wire_mapping.h"

#include <CLI/CLI.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

namespace fdds = eprosima::fastdds::dds;
using hilnet::wire::Command;
using hilnet::wire::Measurement;

namespace {

struct Files {
  std::string identity_ca, cert, key, permissions_ca, governance, permissions;
  bool any() const { return !cert.empty(); }
};

fdds::DomainParticipant* join(int domain, const Files& f) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_XML_profiles_file(HILNET_DEFAULT_DDS_PROFILE);
  fdds::DomainParticipantQos q;
  factory->get_participant_qos_from_profile("hilnet_loopback", q);
  q.name("intruder");
  if (f.any()) {
    auto& p = q.properties().properties();
    auto file = [](const std::string& path) { return "file://" + path; };
    p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(f.identity_ca));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(f.cert));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(f.key));
    p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(f.permissions_ca));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(f.governance));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(f.permissions));
    p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  return factory->create_participant(domain, q);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilnet_intruder: one attack on a plant's topics, for the security tests"};
  int domain = 0;
  std::string instance = "bearing", attack, out;
  double duration_s = 1.0, wait_match_s = 0.0;
  Files f;
  app.add_option("--domain", domain)->required();
  app.add_option("--instance", instance);
  app.add_option("--attack", attack)->required()->check(CLI::IsMember({"status", "measurement", "descriptor", "command"}));
  app.add_option("--duration", duration_s);
  uint32_t controller_id = 666;
  app.add_option("--controller-id", controller_id, "command: the controller id it claims (default 666, one no run declares)");
  app.add_option("--wait-match", wait_match_s, "first wait up to this long for a reader to match (discovery)");
  app.add_option("--out", out)->required();
  app.add_option("--identity-ca", f.identity_ca);
  app.add_option("--cert", f.cert);
  app.add_option("--key", f.key);
  app.add_option("--permissions-ca", f.permissions_ca);
  app.add_option("--governance", f.governance);
  app.add_option("--permissions", f.permissions);
  CLI11_PARSE(app, argc, argv);

  nlohmann::json report = {{"attack", attack}, {"secured", f.any()}};
  auto finish = [&](int code) {
    std::ofstream(out) << report.dump(2) << "\n";
    std::printf("%s\n", report.dump().c_str());
    return code;
  };
  fdds::DomainParticipant* p = join(domain, f);
  if (p == nullptr) {
    report["participant"] = "refused";
    return finish(0);
  }
  report["participant"] = "created";
  const std::string prefix = "hilnet/" + instance + "/";
  fdds::TopicDataType* wire_type = nullptr;
  if (attack == "status") wire_type = new hilnet::wire::PlantStatusPubSubType();
  else if (attack == "descriptor") wire_type = new hilnet::wire::PlantDescriptorPubSubType();
  else if (attack == "measurement") wire_type = new hilnet::wire::MeasurementPubSubType();
  else wire_type = new hilnet::wire::CommandPubSubType();
  fdds::TypeSupport type(wire_type);
  type.register_type(p);
  fdds::Topic* topic = p->create_topic(prefix + attack, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.data_sharing().off();
  const bool periodic = attack == "measurement" || attack == "command";
  // RELIABLE matches best-effort readers (real time) and reliable ones (a
  // lockstep run's measurements) alike.
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = periodic ? fdds::VOLATILE_DURABILITY_QOS : fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriter* w = topic != nullptr && pub != nullptr ? pub->create_datawriter(topic, wq) : nullptr;
  if (w == nullptr) {
    report["writer"] = "refused";
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
    return finish(0);
  }
  report["writer"] = "created";

  // To answer the plant's samples with commands of its own, the attacker
  // reads measurements where it may.
  fdds::DataReader* measurements = nullptr;
  fdds::TypeSupport mtype(new hilnet::wire::MeasurementPubSubType());
  if (attack == "command") {
    mtype.register_type(p);
    fdds::Topic* mt = p->create_topic(prefix + "measurement", mtype.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.data_sharing().off();
    rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    measurements = mt != nullptr && sub != nullptr ? sub->create_datareader(mt, rq) : nullptr;
  }
  report["measurement_reader"] = measurements != nullptr ? "created" : "none";

  // Discovery of a new participant takes a second or two here: an attack
  // that found nobody must not be one that merely came too early.
  const auto match_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_match_s);
  for (fdds::PublicationMatchedStatus st; w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
                                          st.current_count == 0 && std::chrono::steady_clock::now() < match_until;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  int published = 0, matched = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  uint64_t last_seq = 0;
  while (std::chrono::steady_clock::now() < until) {
    fdds::PublicationMatchedStatus status;
    w->get_publication_matched_status(status);
    matched = std::max(matched, status.current_count);
    bool sent = false;
    if (attack == "status") {
      hilnet::wire::PlantStatus s;
      s.seq(1ull << 40);
      s.state(static_cast<uint32_t>(hilnet::PlantState::kFinished));
      sent = w->write(&s);
    } else if (attack == "descriptor") {
      // The bearing's channels with a scale a thousand times off.
      hilnet::PlantDescriptor d;
      d.plant = "bearing";
      d.instance = instance;
      d.sample_rate_hz = 5000;
      d.measurements.push_back({"position", "m", 1e-3, 1e-3, 0, -1, 1, 0});
      d.commands.push_back({"i1", "A", 1, 1, 0, 0, 3, 1});
      d.commands.push_back({"i2", "A", 1, 1, 0, 0, 3, 1});
      hilnet::wire::PlantDescriptor wd;
      hilnet::fastdds::to_wire(d, wd);
      sent = w->write(&wd);
    } else if (attack == "measurement") {
      Measurement m;
      m.seq(1ull << 40);
      m.count(1);
      sent = w->write(&m);
    } else {
      Measurement m;
      fdds::SampleInfo info;
      while (measurements != nullptr && measurements->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) last_seq = m.seq();
      }
      // Full current in the upper coil, none in the lower: the rotor to a face.
      Command c;
      c.seq(last_seq);
      c.controller_id(controller_id);
      c.strength(1u << 30);
      c.count(2);
      c.values()[0] = 3.0;
      c.values()[1] = 0.0;
      sent = w->write(&c);
    }
    published += sent ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::microseconds(periodic ? 200 : 20000));
  }
  report["published"] = published;
  report["matched_readers"] = matched;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  return finish(0);
}
