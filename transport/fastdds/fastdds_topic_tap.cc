// `hilnet echo` over Fast DDS: the readers of the topic asked for, and of the
// descriptor that names a periodic topic's channels, in one participant.
#include "common/realtime_thread.h"
#include "transport/data_signal.h"
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include <cmath>
#include <vector>

namespace hilnet::fastdds {

namespace {

constexpr double kTapPatience_s = 3600.0;

class FastDdsTopicTap final : public TopicTap {
 public:
  FastDdsTopicTap(const DdsOptions& o, TopicKind kind) : kind_(kind), participant_(o, "echo") {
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
      case TopicKind::kMeasurement: return take_as<wire::Measurement, Measurement>(sample);
      case TopicKind::kCommand: return take_as<wire::Command, Command>(sample);
      case TopicKind::kDescriptor: return take_as<wire::PlantDescriptor, PlantDescriptor>(sample);
      case TopicKind::kStatus: return take_as<wire::PlantStatus, PlantStatus>(sample);
      case TopicKind::kControllerStatus: return take_as<wire::ControllerStatus, ControllerStatus>(sample);
      case TopicKind::kControlRequest: return take_as<wire::ControlRequest, ControlRequest>(sample);
      case TopicKind::kTelemetry: return take_as<wire::Telemetry, Telemetry>(sample);
    }
    return false;
  }

  bool take_descriptor(PlantDescriptor& d) override {
    if (descriptor_reader_ == nullptr) return false;
    wire::PlantDescriptor w;
    return take_latest(descriptor_reader_, w, d);
  }

  bool wait(double timeout_s) override {
    return signal_.wait(monotonic_ns() + static_cast<int64_t>(std::llround(timeout_s * 1e9)));
  }

 private:
  template <typename Wire, typename Domain>
  bool take_as(TopicSample& sample) {
    Wire w;
    Domain d;
    for (dds::DataReader* r : readers_) {
      if (take_next(r, w, d)) {
        sample = std::move(d);
        return true;
      }
    }
    return false;
  }

  const TopicKind kind_;
  DataSignal signal_;  // before the readers whose listeners notify it
  Participant participant_;
  std::vector<dds::DataReader*> readers_;
  dds::DataReader* descriptor_reader_ = nullptr;
};

}  // namespace

std::unique_ptr<TopicTap> make_topic_tap(const DdsOptions& options, TopicKind kind) {
  return std::make_unique<FastDdsTopicTap>(options, kind);
}

}  // namespace hilnet::fastdds
