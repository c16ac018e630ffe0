// One DomainParticipant with hilnet's topics and QoS. Internal to transport/.
#pragma once

#include "transport/fastdds/fastdds_transport.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstdint>
#include <string>

namespace hilnet::fastdds {

namespace dds = eprosima::fastdds::dds;

enum class TopicKind { kMeasurement, kCommand, kDescriptor, kStatus };

// Entities are built in the constructor and deleted in the destructor, as in the
// Fast DDS examples.
class Participant {
 public:
  Participant(const FastDdsOptions& options, const std::string& role);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DataWriter* create_writer(TopicKind kind);
  dds::DataReader* create_reader(TopicKind kind);

 private:
  dds::Topic* topic(TopicKind kind);

  FastDdsOptions options_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::TypeSupport measurement_type_;
  dds::TypeSupport command_type_;
  dds::TypeSupport descriptor_type_;
  dds::TypeSupport status_type_;
  dds::Topic* topics_[4] = {nullptr, nullptr, nullptr, nullptr};
};

// Real-time safe: waits for unread data until an absolute CLOCK_MONOTONIC deadline.
bool wait_for_data(dds::DataReader* reader, int64_t deadline_ns) noexcept;

}  // namespace hilnet::fastdds
