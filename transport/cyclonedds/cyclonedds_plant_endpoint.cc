// The plant's side of the Cyclone DDS backend.
#include "transport/cyclonedds/cyclonedds_participant.h"

#include "transport/listener_path.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace hilnet::cyclonedds {

namespace {

class CycloneDdsPlantEndpoint final : public PlantEndpoint {
 public:
  explicit CycloneDdsPlantEndpoint(const DdsOptions& o)
      : listener_path_(o.wake == DdsWake::kListener),
        participant_(o, "plant"),
        measurement_writer_(participant_.create_writer(TopicKind::kMeasurement)),
        descriptor_writer_(participant_.create_writer(TopicKind::kDescriptor)),
        status_writer_(participant_.create_writer(TopicKind::kStatus)),
        telemetry_writer_(participant_.create_writer(TopicKind::kTelemetry)),
        command_reader_(listener_path_ ? participant_.create_reader(TopicKind::kCommand, take_commands, this)
                                       : participant_.create_reader(TopicKind::kCommand, &command_signal_)) {}

  // Releasing the reader first: no callback is under way into a half-destroyed endpoint.
  ~CycloneDdsPlantEndpoint() override { dds_delete(command_reader_); }

  void publish_descriptor(const PlantDescriptor& d) override {
    hilnet_wire_PlantDescriptor w;
    std::vector<hilnet_wire_ChannelDescriptor> channels;
    to_wire(d, w, channels);
    dds_write(descriptor_writer_, &w);
  }

  void publish_status(const PlantStatus& s) override {
    hilnet_wire_PlantStatus w;
    to_wire(s, w);
    dds_write(status_writer_, &w);
  }

  void publish_telemetry(const Telemetry& t) override {
    to_wire(t, telemetry_wire_);
    dds_write(telemetry_writer_, &telemetry_wire_);
  }

  int wait_for_controllers(int expected, double timeout_s) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      dds_publication_matched_status_t pub{};
      dds_subscription_matched_status_t sub{};
      dds_get_publication_matched_status(measurement_writer_, &pub);
      dds_get_subscription_matched_status(command_reader_, &sub);
      const int matched = static_cast<int>(std::min(pub.current_count, sub.current_count));
      if (matched >= expected || std::chrono::steady_clock::now() >= until) return matched;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void publish_measurement(const Measurement& m) noexcept override {
    to_wire(m, measurement_wire_);
    dds_write(measurement_writer_, &measurement_wire_);
  }

  bool take_command(Command& c) noexcept override {
    if (listener_path_) return arrivals_.take(c);
    if (!take_fixed(command_reader_, command_wire_)) return false;
    from_wire(command_wire_, c);
    return true;
  }

  bool wait_command(int64_t deadline_ns) noexcept override {
    return listener_path_ ? arrivals_.wait(deadline_ns) : command_signal_.wait(deadline_ns);
  }

 private:
  // The listener path: commands taken on Cyclone's receive thread as they arrive.
  static void take_commands(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneDdsPlantEndpoint*>(arg);
    Command c;
    while (take_fixed(reader, self->listener_wire_)) {
      from_wire(self->listener_wire_, c);
      self->arrivals_.arrive(c);
    }
  }

  bool listener_path_;
  // What the receive thread's callback touches, made before the reader that
  // calls it (the participant_ below) and destroyed after it.
  DataSignal command_signal_;
  Arrivals<Command> arrivals_;
  hilnet_wire_Command listener_wire_{};
  Participant participant_;
  dds_entity_t measurement_writer_;
  dds_entity_t descriptor_writer_;
  dds_entity_t status_writer_;
  dds_entity_t telemetry_writer_;
  hilnet_wire_Telemetry telemetry_wire_{};  // 6 KB: kept, not on the telemetry thread's stack
  dds_entity_t command_reader_;
  hilnet_wire_Measurement measurement_wire_{};
  hilnet_wire_Command command_wire_{};
};

}  // namespace

std::unique_ptr<PlantEndpoint> make_plant_endpoint(const DdsOptions& options) {
  return std::make_unique<CycloneDdsPlantEndpoint>(options);
}

}  // namespace hilnet::cyclonedds
