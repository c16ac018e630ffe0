// `hilnet echo` over Cyclone DDS: the readers of the topic asked for, and of
// the descriptor that names a periodic topic's channels, in one participant.
#include "common/realtime_thread.h"
#include "transport/cyclonedds/cyclonedds_participant.h"
#include "transport/data_signal.h"

#include <cmath>
#include <vector>

namespace hilnet::cyclonedds {

namespace {

constexpr double kTapPatience_s = 3600.0;

class CycloneDdsTopicTap final : public TopicTap {
 public:
  CycloneDdsTopicTap(const DdsOptions& o, TopicKind kind) : kind_(kind), participant_(o, "echo") {
    readers_.push_back(participant_.create_reader(kind, &signal_));
    // A shared reader matches no exclusive writer: a run with dds.command_qos:
    // failover sends its commands with exclusive ownership, others without.
    // Its deadline and lease ask for no more than any writer offers.
    if (kind == TopicKind::kCommand) {
      DdsOptions exclusive = o;
      exclusive.failover_command_qos = true;
      exclusive.command_deadline_s = kTapPatience_s;
      exclusive.liveliness_lease_s = kTapPatience_s;
      readers_.push_back(participant_.create_reader_as(kind, exclusive, &signal_));
    }
    if (named_by_descriptor(kind)) descriptor_reader_ = participant_.create_reader(TopicKind::kDescriptor);
  }

  bool take(TopicSample& sample) override {
    switch (kind_) {
      case TopicKind::kMeasurement: return take_fixed_as<hilnet_wire_Measurement, Measurement>(sample);
      case TopicKind::kCommand: return take_fixed_as<hilnet_wire_Command, Command>(sample);
      case TopicKind::kDescriptor: return take_loaned_as<hilnet_wire_PlantDescriptor, PlantDescriptor>(sample);
      case TopicKind::kStatus: return take_fixed_as<hilnet_wire_PlantStatus, PlantStatus>(sample);
      case TopicKind::kControllerStatus: return take_loaned_as<hilnet_wire_ControllerStatus, ControllerStatus>(sample);
      case TopicKind::kControlRequest: return take_loaned_as<hilnet_wire_ControlRequest, ControlRequest>(sample);
      case TopicKind::kTelemetry: return take_fixed_as<hilnet_wire_Telemetry, Telemetry>(sample);
    }
    return false;
  }

  bool take_descriptor(PlantDescriptor& d) override {
    bool got = false;
    while (descriptor_reader_ > 0 && take_loaned<hilnet_wire_PlantDescriptor>(descriptor_reader_, d)) got = true;
    return got;
  }

  bool wait(double timeout_s) override {
    return signal_.wait(monotonic_ns() + static_cast<int64_t>(std::llround(timeout_s * 1e9)));
  }

 private:
  template <typename Wire, typename Domain>
  bool take_fixed_as(TopicSample& sample) {
    Wire w;
    for (const dds_entity_t r : readers_) {
      if (take_fixed(r, w)) {
        Domain d;
        from_wire(w, d);
        sample = std::move(d);
        return true;
      }
    }
    return false;
  }

  template <typename Wire, typename Domain>
  bool take_loaned_as(TopicSample& sample) {
    Domain d;
    for (const dds_entity_t r : readers_) {
      if (take_loaned<Wire>(r, d)) {
        sample = std::move(d);
        return true;
      }
    }
    return false;
  }

  const TopicKind kind_;
  DataSignal signal_;  // before the readers whose listeners notify it
  Participant participant_;
  std::vector<dds_entity_t> readers_;
  dds_entity_t descriptor_reader_ = 0;
};

}  // namespace

std::unique_ptr<TopicTap> make_topic_tap(const DdsOptions& options, TopicKind kind) {
  return std::make_unique<CycloneDdsTopicTap>(options, kind);
}

}  // namespace hilnet::cyclonedds
