// One DomainParticipant with hilnet's topics and QoS. Internal to transport/.
#pragma once

#include "transport/fastdds/fastdds_transport.h"
#include "transport/data_signal.h"
#include "transport/fastdds/wire_mapping.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hilnet::fastdds {

namespace dds = eprosima::fastdds::dds;


// Counts the remote participants DDS-Security refused (failed authentication,
// or permissions not signed by this run's CA). Called on Fast DDS's threads.
class SecurityWatch final : public dds::DomainParticipantListener {
 public:
  void onParticipantAuthentication(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
  uint64_t refused() const noexcept { return refused_.load(std::memory_order_relaxed); }

 private:
  std::atomic<uint64_t> refused_{0};
};

// Notifies a DataSignal when its reader gets data (on Fast DDS's receive thread).
class SignalOnData final : public dds::DataReaderListener {
 public:
  explicit SignalOnData(DataSignal& signal) : signal_(signal) {}
  void on_data_available(dds::DataReader*) override { signal_.notify(); }

 private:
  DataSignal& signal_;
};

// Entities are built in the constructor and deleted in the destructor, as in the
// Fast DDS examples.
class Participant {
 public:
  Participant(const DdsOptions& options, const std::string& role);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DataWriter* create_writer(TopicKind kind);
  // With a signal, the reader's data_available notifies it.
  dds::DataReader* create_reader(TopicKind kind, DataSignal* signal = nullptr);
  // The listener hears data_available only, on Fast DDS's receive thread; it
  // must outlive the participant.
  dds::DataReader* create_reader(TopicKind kind, dds::DataReaderListener* listener);
  // A reader with the QoS that other options would give it (hilnet echo: an
  // exclusive command reader beside a shared one, in one participant).
  dds::DataReader* create_reader_as(TopicKind kind, const DdsOptions& qos_of, DataSignal* signal);
  // Not real-time safe: a command writer's new ownership strength, announced
  // through discovery; throws std::runtime_error when Fast DDS refuses.
  static void set_ownership_strength(dds::DataWriter* writer, uint32_t strength);
  // Not real-time safe: remote participants DDS-Security refused so far (0
  // without security): failed authentication, or permissions that do not
  // verify against this run's CA.
  uint64_t participants_refused() const;

 private:
  dds::Topic* topic(TopicKind kind);
  std::string topic_name(TopicKind kind) const;  // hilnet/<instance>/<kind>
  [[noreturn]] void refused(const char* what, TopicKind kind) const;
  dds::DataReader* create_reader(TopicKind kind, dds::DataReaderListener* listener, const DdsOptions& qos_of);

  DdsOptions options_;
  SecurityWatch watch_;  // outlives the participant it listens to
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::TypeSupport measurement_type_;
  dds::TypeSupport command_type_;
  dds::TypeSupport descriptor_type_;
  dds::TypeSupport status_type_;
  dds::TypeSupport controller_status_type_;
  dds::TypeSupport control_request_type_;
  dds::TypeSupport telemetry_type_;
  dds::Topic* topics_[kTopicKinds] = {};
  std::vector<std::unique_ptr<SignalOnData>> listeners_;  // outlive the readers: deleted after them
};

// The oldest valid sample of r, mapped to its domain frame; false when none.
// Real-time safe for the fixed-size types when w is pre-sized.
template <typename Wire, typename Domain>
bool take_next(dds::DataReader* r, Wire& w, Domain& out) {
  dds::SampleInfo info;
  while (r->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    from_wire(w, out);
    return true;
  }
  return false;
}

// The newest valid sample of r, dropping older ones; false when none.
template <typename Wire, typename Domain>
bool take_latest(dds::DataReader* r, Wire& w, Domain& out) {
  bool got = false;
  while (take_next(r, w, out)) got = true;
  return got;
}

}  // namespace hilnet::fastdds
