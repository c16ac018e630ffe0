// What `hilnet control` and `hilnet scope` see of a plant over Fast DDS.
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <thread>

namespace hilnet::fastdds {

namespace {

class FastDdsOperatorEndpoint final : public OperatorEndpoint {
 public:
  FastDdsOperatorEndpoint(const DdsOptions& o, bool read_only)
      : participant_(o, "operator"),
        request_writer_(read_only ? nullptr : participant_.create_writer(TopicKind::kControlRequest)),
        status_reader_(participant_.create_reader(TopicKind::kControllerStatus)),
        telemetry_reader_(participant_.create_reader(TopicKind::kTelemetry)),
        descriptor_reader_(participant_.create_reader(TopicKind::kDescriptor)) {}

  bool publish_request(const ControlRequest& r, int readers, double timeout_s) override {
    if (request_writer_ == nullptr) return false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    dds::PublicationMatchedStatus matched;
    while (request_writer_->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK &&
           matched.current_count < readers) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    wire::ControlRequest w;
    to_wire(r, w);
    if (!request_writer_->write(&w)) return false;
    const double left = std::chrono::duration<double>(until - std::chrono::steady_clock::now()).count();
    const double wait_s = std::max(0.01, left);
    return request_writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<int32_t>(wait_s),
                                              static_cast<uint32_t>((wait_s - static_cast<int32_t>(wait_s)) * 1e9))) ==
           ReturnCode_t::RETCODE_OK;
  }

  bool take_controller_status(ControllerStatus& s) override {
    wire::ControllerStatus w;
    return take_next(status_reader_, w, s);
  }

  bool take_telemetry(Telemetry& t) override {
    wire::Telemetry w;
    return take_next(telemetry_reader_, w, t);
  }

  bool take_descriptor(PlantDescriptor& d) override {
    wire::PlantDescriptor w;
    return take_latest(descriptor_reader_, w, d);
  }

 private:
  Participant participant_;
  dds::DataWriter* request_writer_;
  dds::DataReader* status_reader_;
  dds::DataReader* telemetry_reader_;
  dds::DataReader* descriptor_reader_;
};

}  // namespace

std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const DdsOptions& options, bool read_only) {
  return std::make_unique<FastDdsOperatorEndpoint>(options, read_only);
}

}  // namespace hilnet::fastdds
