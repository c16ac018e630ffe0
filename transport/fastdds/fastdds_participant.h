// One DomainParticipant with hilnet's topics and QoS. Internal to transport/.
#pragma once

#include "transport/fastdds/fastdds_transport.h"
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
#include <string>

namespace hilnet::fastdds {

namespace dds = eprosima::fastdds::dds;

enum class TopicKind { kMeasurement, kCommand, kDescriptor, kStatus, kControllerStatus, kControlRequest };
constexpr int kTopicKinds = 6;

// Counts the remote participants DDS-Security refused (failed authentication,
// or permissions not signed by this run's CA). Called on Fast DDS's threads.
class SecurityWatch final : public dds::DomainParticipantListener {
 public:
  void onParticipantAuthentication(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
  uint64_t refused() const noexcept { return refused_.load(std::memory_order_relaxed); }

 private:
  std::atomic<uint64_t> refused_{0};
};

// Entities are built in the constructor and deleted in the destructor, as in the
// Fast DDS examples.
class Participant {
 public:
  Participant(const FastDdsOptions& options, const std::string& role);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DataWriter* create_writer(TopicKind kind);
  // The listener, if given, hears data_available only.
  dds::DataReader* create_reader(TopicKind kind, dds::DataReaderListener* listener = nullptr);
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

  FastDdsOptions options_;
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
  dds::Topic* topics_[kTopicKinds] = {};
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

// Wakes a loop thread when its reader gets data. The listener only signals an
// eventfd; the loop thread takes the data itself. The wait is a ppoll, whose
// timeout is as punctual as a nanosleep (a Fast DDS timed wait wakes about
// 30 us later on this kind of machine, which a 200 us period cannot spare).
class DataSignal final : public dds::DataReaderListener {
 public:
  DataSignal();
  ~DataSignal() override;
  DataSignal(const DataSignal&) = delete;
  DataSignal& operator=(const DataSignal&) = delete;

  void on_data_available(dds::DataReader* reader) override;
  // Real-time safe: true when data arrived before the absolute CLOCK_MONOTONIC deadline.
  bool wait(int64_t deadline_ns) noexcept;

 private:
  int fd_;
};

}  // namespace hilnet::fastdds
