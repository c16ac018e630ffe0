// What `hilnet control` and `hilnet scope` see of a plant over Cyclone DDS.
#include "transport/cyclonedds/cyclonedds_participant.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace hilnet::cyclonedds {

namespace {

class CycloneDdsOperatorEndpoint final : public OperatorEndpoint {
 public:
  CycloneDdsOperatorEndpoint(const DdsOptions& o, bool read_only)
      : participant_(o, "operator"),
        request_writer_(read_only ? 0 : participant_.create_writer(TopicKind::kControlRequest)),
        status_reader_(participant_.create_reader(TopicKind::kControllerStatus)),
        telemetry_reader_(participant_.create_reader(TopicKind::kTelemetry)),
        descriptor_reader_(participant_.create_reader(TopicKind::kDescriptor)) {}

  bool publish_request(const ControlRequest& r, int readers, double timeout_s) override {
    if (request_writer_ <= 0) return false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    dds_publication_matched_status_t matched{};
    while (dds_get_publication_matched_status(request_writer_, &matched) == DDS_RETCODE_OK &&
           static_cast<int>(matched.current_count) < readers) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    hilnet_wire_ControlRequest w;
    to_wire(r, w);
    if (dds_write(request_writer_, &w) != DDS_RETCODE_OK) return false;
    const double left_s = std::max(0.01, std::chrono::duration<double>(until - std::chrono::steady_clock::now()).count());
    return dds_wait_for_acks(request_writer_, static_cast<dds_duration_t>(left_s * 1e9)) == DDS_RETCODE_OK;
  }

  bool take_controller_status(ControllerStatus& s) override {
    return take_loaned<hilnet_wire_ControllerStatus>(status_reader_, s);
  }

  bool take_telemetry(Telemetry& t) override {
    hilnet_wire_Telemetry w;
    if (!take_fixed(telemetry_reader_, w)) return false;
    from_wire(w, t);
    return true;
  }

  bool take_descriptor(PlantDescriptor& d) override {
    bool got = false;
    while (take_loaned<hilnet_wire_PlantDescriptor>(descriptor_reader_, d)) got = true;
    return got;
  }

 private:
  Participant participant_;
  dds_entity_t request_writer_;
  dds_entity_t status_reader_;
  dds_entity_t telemetry_reader_;
  dds_entity_t descriptor_reader_;
};

}  // namespace

std::unique_ptr<OperatorEndpoint> make_operator_endpoint(const DdsOptions& options, bool read_only) {
  return std::make_unique<CycloneDdsOperatorEndpoint>(options, read_only);
}

}  // namespace hilnet::cyclonedds
