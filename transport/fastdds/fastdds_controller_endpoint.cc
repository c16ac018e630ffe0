// The controller's side of the Fast DDS backend.
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include "common/realtime_thread.h"
#include "transport/listener_path.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <atomic>
#include <chrono>
#include <thread>

namespace hilnet::fastdds {

namespace {

class FastDdsControllerEndpoint;

// The listener path: measurements taken on Fast DDS's receive thread and
// handed to the loop's handler there.
class MeasurementTaker final : public dds::DataReaderListener {
 public:
  explicit MeasurementTaker(FastDdsControllerEndpoint& endpoint) : endpoint_(endpoint) {}
  void on_data_available(dds::DataReader* r) override;

 private:
  FastDdsControllerEndpoint& endpoint_;
};

class FastDdsControllerEndpoint final : public ControllerEndpoint {
 public:
  explicit FastDdsControllerEndpoint(const DdsOptions& o)
      : failover_qos_(o.failover_command_qos),
        every_measurement_(o.every_measurement),
        listener_path_(o.wake == DdsWake::kListener),
        participant_(o, "controller"),
        command_writer_(participant_.create_writer(TopicKind::kCommand)),
        measurement_reader_(listener_path_ ? participant_.create_reader(TopicKind::kMeasurement, &measurement_taker_)
                                           : participant_.create_reader(TopicKind::kMeasurement, &measurement_signal_)),
        descriptor_reader_(participant_.create_reader(TopicKind::kDescriptor)),
        status_reader_(participant_.create_reader(TopicKind::kStatus)),
        controller_status_writer_(participant_.create_writer(TopicKind::kControllerStatus)),
        request_reader_(participant_.create_reader(TopicKind::kControlRequest)),
        peer_status_reader_(participant_.create_reader(TopicKind::kControllerStatus)) {}

  bool read_descriptor(PlantDescriptor& d, double timeout_s) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    wire::PlantDescriptor w;
    dds::SampleInfo info;
    while (std::chrono::steady_clock::now() < until) {
      if (!descriptor_reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000))) continue;
      while (descriptor_reader_->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        from_wire(w, d);
        descriptor_writer_ = info.sample_identity.writer_guid().guidPrefix;
        return true;
      }
    }
    return false;
  }

  void pin_plant() override {
    plant_ = descriptor_writer_;
    pinned_.store(true, std::memory_order_release);
  }

  uint64_t foreign_samples() const noexcept override { return foreign_.load(std::memory_order_relaxed); }

  void publish_command(const Command& c) noexcept override {
    to_wire(c, command_wire_);
    command_writer_->write(&command_wire_);
  }

  bool take_measurement(Measurement& m) noexcept override {
    if (listener_path_) return false;  // the receive thread takes them
    return take_from_plant(measurement_reader_, measurement_wire_, m, every_measurement_);
  }

  bool deliver_measurements_to(MeasurementHandler* handler) override {
    if (!listener_path_) return false;
    relay_.attach(handler);
    return true;
  }

  // Receive thread (listener path): every measurement the plant wrote, in order.
  void relay_measurements(dds::DataReader* r) noexcept {
    Measurement m;
    while (take_from_plant(r, listener_wire_, m, true)) relay_.deliver(m);
  }

  bool wait_measurement(int64_t deadline_ns) noexcept override {
    return measurement_signal_.wait(deadline_ns);
  }

  bool take_status(PlantStatus& s) noexcept override { return take_from_plant(status_reader_, status_wire_, s, false); }

  void publish_controller_status(const ControllerStatus& s) override {
    wire::ControllerStatus w;
    to_wire(s, w);
    controller_status_writer_->write(&w);
  }

  bool take_control_request(ControlRequest& r) override {
    wire::ControlRequest w;
    dds::SampleInfo info;
    while (request_reader_->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && from_wire(w, r)) return true;
    }
    return false;
  }

  bool take_controller_status(ControllerStatus& s) override {
    wire::ControllerStatus w;
    return take_next(peer_status_reader_, w, s);
  }

  uint64_t participants_refused() const override { return participant_.participants_refused(); }

  // The newest valid sample the plant wrote (or the next one, `in_order`),
  // once it is pinned; samples of other writers are counted and dropped.
  // Real-time safe.
  // Real-time safe; the receive thread and the loop thread call it on different readers.
  template <typename Wire, typename Domain>
  bool take_from_plant(dds::DataReader* r, Wire& w, Domain& out, bool in_order) noexcept {
    bool got = false;
    dds::SampleInfo info;
    while (r->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (pinned_.load(std::memory_order_acquire) && info.sample_identity.writer_guid().guidPrefix != plant_) {
        foreign_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      from_wire(w, out);
      got = true;
      if (in_order) break;
    }
    return got;
  }

  void set_ownership_strength(uint32_t strength) override {
    // Only the failover QoS uses DDS ownership; otherwise the plant arbitrates
    // by the strength each command carries.
    if (failover_qos_) Participant::set_ownership_strength(command_writer_, strength);
  }

 private:
  bool failover_qos_;
  bool every_measurement_;
  bool listener_path_;
  // What the receive thread's listener touches, made before the reader that
  // calls it (the participant_ below) and destroyed after it.
  DataSignal measurement_signal_;
  MeasurementRelay relay_;
  MeasurementTaker measurement_taker_{*this};
  wire::Measurement listener_wire_;
  eprosima::fastrtps::rtps::GuidPrefix_t plant_;
  std::atomic<bool> pinned_{false};  // set before the loop starts (pin_plant), read by the receive thread after
  std::atomic<uint64_t> foreign_{0};
  Participant participant_;
  dds::DataWriter* command_writer_;
  dds::DataReader* measurement_reader_;
  dds::DataReader* descriptor_reader_;
  dds::DataReader* status_reader_;
  dds::DataWriter* controller_status_writer_;
  dds::DataReader* request_reader_;
  dds::DataReader* peer_status_reader_;
  wire::Command command_wire_;
  wire::Measurement measurement_wire_;
  wire::PlantStatus status_wire_;
  eprosima::fastrtps::rtps::GuidPrefix_t descriptor_writer_;  // of the descriptor read last
};

void MeasurementTaker::on_data_available(dds::DataReader* r) { endpoint_.relay_measurements(r); }

}  // namespace

std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const DdsOptions& options) {
  return std::make_unique<FastDdsControllerEndpoint>(options);
}

}  // namespace hilnet::fastdds
