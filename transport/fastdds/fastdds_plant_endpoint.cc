// The plant's side of the Fast DDS backend.
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include "common/realtime_thread.h"
#include "transport/listener_path.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <chrono>
#include <thread>

namespace hilnet::fastdds {

namespace {

// The listener path: commands taken on Fast DDS's receive thread as they arrive.
class CommandTaker final : public dds::DataReaderListener {
 public:
  explicit CommandTaker(Arrivals<Command>& arrivals) : arrivals_(arrivals) {}
  void on_data_available(dds::DataReader* r) override {
    Command c;
    while (take_next(r, wire_, c)) arrivals_.arrive(c);
  }

 private:
  Arrivals<Command>& arrivals_;
  wire::Command wire_;  // pre-sized: taking never allocates
};

class FastDdsPlantEndpoint final : public PlantEndpoint {
 public:
  explicit FastDdsPlantEndpoint(const DdsOptions& o)
      : listener_path_(o.wake == DdsWake::kListener),
        participant_(o, "plant"),
        measurement_writer_(participant_.create_writer(TopicKind::kMeasurement)),
        descriptor_writer_(participant_.create_writer(TopicKind::kDescriptor)),
        status_writer_(participant_.create_writer(TopicKind::kStatus)),
        telemetry_writer_(participant_.create_writer(TopicKind::kTelemetry)),
        command_reader_(listener_path_ ? participant_.create_reader(TopicKind::kCommand, &command_taker_)
                                       : participant_.create_reader(TopicKind::kCommand, &command_signal_)) {}

  void publish_descriptor(const PlantDescriptor& d) override {
    wire::PlantDescriptor w;
    to_wire(d, w);
    descriptor_writer_->write(&w);
  }

  void publish_status(const PlantStatus& s) override {
    wire::PlantStatus w;
    to_wire(s, w);
    status_writer_->write(&w);
  }

  void publish_telemetry(const Telemetry& t) override {
    to_wire(t, telemetry_wire_);
    telemetry_writer_->write(&telemetry_wire_);
  }

  int wait_for_controllers(int expected, double timeout_s) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int matched = 0;
    while (true) {
      dds::PublicationMatchedStatus pub;
      dds::SubscriptionMatchedStatus sub;
      measurement_writer_->get_publication_matched_status(pub);
      command_reader_->get_subscription_matched_status(sub);
      matched = std::min(pub.current_count, sub.current_count);
      if (matched >= expected || std::chrono::steady_clock::now() >= until) return matched;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void publish_measurement(const Measurement& m) noexcept override {
    to_wire(m, measurement_wire_);
    measurement_writer_->write(&measurement_wire_);
  }

  bool take_command(Command& c) noexcept override {
    return listener_path_ ? arrivals_.take(c) : take_next(command_reader_, command_wire_, c);
  }

  bool wait_command(int64_t deadline_ns) noexcept override {
    return listener_path_ ? arrivals_.wait(deadline_ns) : command_signal_.wait(deadline_ns);
  }

  uint64_t participants_refused() const override { return participant_.participants_refused(); }

 private:
  bool listener_path_;
  DataSignal command_signal_;        // these outlive the reader that calls them
  Arrivals<Command> arrivals_;
  CommandTaker command_taker_{arrivals_};
  Participant participant_;
  dds::DataWriter* measurement_writer_;
  dds::DataWriter* descriptor_writer_;
  dds::DataWriter* status_writer_;
  dds::DataWriter* telemetry_writer_;
  wire::Telemetry telemetry_wire_;  // 6 KB: kept, not on the telemetry thread's stack
  dds::DataReader* command_reader_;
  wire::Measurement measurement_wire_;  // pre-sized: publishing never allocates
  wire::Command command_wire_;
};

}  // namespace

std::unique_ptr<PlantEndpoint> make_plant_endpoint(const DdsOptions& options) {
  return std::make_unique<FastDdsPlantEndpoint>(options);
}

}  // namespace hilnet::fastdds
