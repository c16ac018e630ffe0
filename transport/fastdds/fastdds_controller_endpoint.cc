// The controller's side of the Fast DDS backend.
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include "common/realtime_thread.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <thread>

namespace hilnet::fastdds {

namespace {

class FastDdsControllerEndpoint final : public ControllerEndpoint {
 public:
  explicit FastDdsControllerEndpoint(const DdsOptions& o)
      : failover_qos_(o.failover_command_qos),
        every_measurement_(o.every_measurement),
        participant_(o, "controller"),
        command_writer_(participant_.create_writer(TopicKind::kCommand)),
        measurement_reader_(participant_.create_reader(TopicKind::kMeasurement, &measurement_signal_)),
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
    pinned_ = true;
  }

  uint64_t foreign_samples() const noexcept override { return foreign_; }

  void publish_command(const Command& c) noexcept override {
    to_wire(c, command_wire_);
    command_writer_->write(&command_wire_);
  }

  bool take_measurement(Measurement& m) noexcept override {
    return take_from_plant(measurement_reader_, measurement_wire_, m, every_measurement_);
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
  template <typename Wire, typename Domain>
  bool take_from_plant(dds::DataReader* r, Wire& w, Domain& out, bool in_order) noexcept {
    bool got = false;
    while (r->take_next_sample(&w, &sample_info_) == ReturnCode_t::RETCODE_OK) {
      if (!sample_info_.valid_data) continue;
      if (pinned_ && sample_info_.sample_identity.writer_guid().guidPrefix != plant_) {
        ++foreign_;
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
  DataSignal measurement_signal_;  // outlives the reader it listens to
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
  dds::SampleInfo sample_info_;
  eprosima::fastrtps::rtps::GuidPrefix_t descriptor_writer_;  // of the descriptor read last
  eprosima::fastrtps::rtps::GuidPrefix_t plant_;
  bool pinned_ = false;
  uint64_t foreign_ = 0;
};

}  // namespace

std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const DdsOptions& options) {
  return std::make_unique<FastDdsControllerEndpoint>(options);
}

}  // namespace hilnet::fastdds
