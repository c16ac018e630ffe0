// The controller's side of the Cyclone DDS backend.
#include "transport/cyclonedds/cyclonedds_participant.h"

#include "common/realtime_thread.h"
#include "transport/listener_path.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cstring>

namespace hilnet::cyclonedds {

namespace {

// Whether a writer belongs to the pinned plant participant. Cyclone names a
// sample's writer by a local instance handle; its participant is looked up
// once per writer (that allocates) and the verdict kept. The plant's writers
// keep slots of their own: strangers, however many, evict only each other,
// and the plant's samples never go back to the lookup.
class WriterVerdicts {
 public:
  // Real-time safe once the plant's writer has been seen.
  bool from_plant(dds_entity_t reader, dds_instance_handle_t writer, const dds_guid_t& plant) noexcept {
    for (dds_instance_handle_t w : plant_writers_) {
      if (w == writer) return true;
    }
    for (dds_instance_handle_t w : strangers_) {
      if (w == writer) return false;
    }
    dds_guid_t participant{};
    const bool plant_writer = writer_participant(reader, writer, participant) &&
                              std::memcmp(participant.v, plant.v, sizeof(plant.v)) == 0;
    if (plant_writer) plant_writers_[next_plant_++ % plant_writers_.size()] = writer;
    else strangers_[next_stranger_++ % strangers_.size()] = writer;
    return plant_writer;
  }

 private:
  std::array<dds_instance_handle_t, 2> plant_writers_{};  // a plant restarts its writer rarely
  std::array<dds_instance_handle_t, 8> strangers_{};
  std::size_t next_plant_ = 0, next_stranger_ = 0;
};

class CycloneDdsControllerEndpoint final : public ControllerEndpoint {
 public:
  explicit CycloneDdsControllerEndpoint(const DdsOptions& o)
      : failover_qos_(o.failover_command_qos),
        every_measurement_(o.every_measurement),
        listener_path_(o.wake == DdsWake::kListener),
        participant_(o, "controller"),
        command_writer_(participant_.create_writer(TopicKind::kCommand)),
        measurement_reader_(listener_path_
                                ? participant_.create_reader(TopicKind::kMeasurement, relay_measurements, this)
                                : participant_.create_reader(TopicKind::kMeasurement, &measurement_signal_)),
        descriptor_reader_(participant_.create_reader(TopicKind::kDescriptor, &descriptor_signal_)),
        status_reader_(participant_.create_reader(TopicKind::kStatus)),
        controller_status_writer_(participant_.create_writer(TopicKind::kControllerStatus)),
        request_reader_(participant_.create_reader(TopicKind::kControlRequest)),
        peer_status_reader_(participant_.create_reader(TopicKind::kControllerStatus)) {}

  // Releasing the reader first: no callback is under way into a half-destroyed endpoint.
  ~CycloneDdsControllerEndpoint() override { dds_delete(measurement_reader_); }

  bool read_descriptor(PlantDescriptor& d, double timeout_s) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      dds_instance_handle_t writer = 0;
      if (take_loaned<hilnet_wire_PlantDescriptor>(descriptor_reader_, d, &writer)) {
        descriptor_writer_known_ = writer_participant(descriptor_reader_, writer, descriptor_participant_);
        return true;
      }
      if (std::chrono::steady_clock::now() >= until) return false;
      descriptor_signal_.wait(monotonic_ns() + 50'000'000);
    }
  }

  // A descriptor whose writer could not be looked up pins nobody: every
  // sample is then foreign (fail closed).
  void pin_plant() override {
    plant_ = descriptor_writer_known_ ? descriptor_participant_ : dds_guid_t{};
    pinned_.store(true, std::memory_order_release);
  }

  uint64_t foreign_samples() const noexcept override { return foreign_.load(std::memory_order_relaxed); }

  void publish_command(const Command& c) noexcept override {
    to_wire(c, command_wire_);
    dds_write(command_writer_, &command_wire_);
  }

  bool take_measurement(Measurement& m) noexcept override {
    if (listener_path_) return false;  // the receive thread takes them
    return take_from_plant(measurement_reader_, measurement_verdicts_, measurement_wire_, m, every_measurement_);
  }

  bool deliver_measurements_to(MeasurementHandler* handler) override {
    if (!listener_path_) return false;
    relay_.attach(handler);
    return true;
  }

  bool wait_measurement(int64_t deadline_ns) noexcept override { return measurement_signal_.wait(deadline_ns); }

  bool take_status(PlantStatus& s) noexcept override {
    return take_from_plant(status_reader_, status_verdicts_, status_wire_, s, false);
  }

  void publish_controller_status(const ControllerStatus& s) override {
    hilnet_wire_ControllerStatus w;
    to_wire(s, w);
    dds_write(controller_status_writer_, &w);
  }

  bool take_control_request(ControlRequest& r) override {
    return take_loaned<hilnet_wire_ControlRequest>(request_reader_, r);
  }

  bool take_controller_status(ControllerStatus& s) override {
    return take_loaned<hilnet_wire_ControllerStatus>(peer_status_reader_, s);
  }

  void set_ownership_strength(uint32_t strength) override {
    // As on Fast DDS: only the failover QoS uses DDS ownership; otherwise the
    // plant arbitrates by the strength each command carries.
    if (!failover_qos_) return;
    dds_qos_t* q = dds_create_qos();
    dds_qset_ownership_strength(q, static_cast<int32_t>(strength));
    const dds_return_t rc = dds_set_qos(command_writer_, q);
    dds_delete_qos(q);
    if (rc != DDS_RETCODE_OK) {
      throw std::runtime_error("Cyclone DDS refused ownership strength " + std::to_string(strength) + ": " +
                               dds_strretcode(rc));
    }
  }

 private:
  // The listener path, on Cyclone's receive thread: every measurement the plant wrote, in order.
  static void relay_measurements(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneDdsControllerEndpoint*>(arg);
    Measurement m;
    while (self->take_from_plant(reader, self->measurement_verdicts_, self->measurement_wire_, m, true)) {
      self->relay_.deliver(m);
    }
  }

  // The newest valid sample the plant wrote (or the next one, `in_order`),
  // once it is pinned; samples of other writers are counted and dropped.
  template <typename Wire, typename Domain>
  bool take_from_plant(dds_entity_t r, WriterVerdicts& verdicts, Wire& w, Domain& out, bool in_order) noexcept {
    bool got = false;
    dds_instance_handle_t writer = 0;
    while (take_fixed(r, w, &writer)) {
      if (pinned_.load(std::memory_order_acquire) && !verdicts.from_plant(r, writer, plant_)) {
        foreign_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      from_wire(w, out);
      got = true;
      if (in_order) break;
    }
    return got;
  }

  bool failover_qos_;
  bool every_measurement_;
  bool listener_path_;
  // What the receive thread's callbacks touch, made before the readers that
  // call them (the participant_ below) and destroyed after them.
  DataSignal measurement_signal_;
  MeasurementRelay relay_;
  DataSignal descriptor_signal_;
  hilnet_wire_Measurement measurement_wire_{};
  WriterVerdicts measurement_verdicts_;
  dds_guid_t plant_{};
  std::atomic<bool> pinned_{false};  // set before the loop starts, read by the receive thread after
  std::atomic<uint64_t> foreign_{0};
  Participant participant_;
  dds_entity_t command_writer_;
  dds_entity_t measurement_reader_;
  dds_entity_t descriptor_reader_;
  dds_entity_t status_reader_;
  dds_entity_t controller_status_writer_;
  dds_entity_t request_reader_;
  dds_entity_t peer_status_reader_;
  hilnet_wire_Command command_wire_{};
  hilnet_wire_PlantStatus status_wire_{};
  WriterVerdicts status_verdicts_;
  dds_guid_t descriptor_participant_{};  // of the descriptor read last
  bool descriptor_writer_known_ = false;
};

}  // namespace

std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const DdsOptions& options) {
  return std::make_unique<CycloneDdsControllerEndpoint>(options);
}

}  // namespace hilnet::cyclonedds
