// What `hilnet control` sees of a plant's controllers over Fast DDS.
#include "transport/fastdds/fastdds_participant.h"
#include "transport/fastdds/wire_mapping.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <thread>

namespace hilnet::fastdds {

namespace {

class FastDdsOperatorEndpoint final : public OperatorEndpoint {
 public:
  explicit FastDdsOperatorEndpoint(const DdsOptions& o)
      : participant_(o, "operator"),
        request_writer_(participant_.create_writer(TopicKind::kControlRequest)),
        status_reader_(participant_.create_reader(TopicKind::kControllerStatus)),
        measurement_reader_(participant_.create_reader(TopicKind::kMeasurement)) {}

  bool publish_request(const ControlRequest& r, int readers, double timeout_s) override {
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

  bool take_latest_measurement(Measurement& m) override {
    wire::Measurement w;
    return take_latest(measurement_reader_, w, m);
  }

 private:
  Participant participant_;
  dds::DataWriter* request_writer_;
  dds::DataReader* status_reader_;
  dds::DataReader* measurement_reader_;
};

}  // namespace

std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const DdsOptions& options) {
  return std::make_unique<FastDdsOperatorEndpoint>(options);
}

}  // namespace hilnet::fastdds
