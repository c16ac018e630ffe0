// One Cyclone DDS participant with hilnet's topics and the same QoS as the
// Fast DDS backend (transport/fastdds/fastdds_participant.cc says why each
// is what it is). Internal to transport/.
#pragma once

#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/cyclonedds/wire_mapping.h"
#include "transport/data_signal.h"

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <type_traits>

namespace hilnet::cyclonedds {


// Entities are made in the constructor; deleting the participant deletes them.
class Participant {
 public:
  Participant(const DdsOptions& options, const std::string& role);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t create_writer(TopicKind kind);
  // With a signal, the reader's data_available notifies it (on Cyclone's receive thread).
  dds_entity_t create_reader(TopicKind kind, DataSignal* signal = nullptr);
  // With on_data(reader, arg) called on Cyclone's receive thread.
  dds_entity_t create_reader(TopicKind kind, dds_on_data_available_fn on_data, void* arg);
  // A reader with the QoS that other options would give it (hilnet echo: an
  // exclusive command reader beside a shared one, in one participant).
  dds_entity_t create_reader_as(TopicKind kind, const DdsOptions& qos_of, DataSignal* signal);

 private:
  dds_entity_t topic(TopicKind kind);
  dds_entity_t create_reader(TopicKind kind, const DdsOptions& qos_of, dds_on_data_available_fn on_data, void* arg);
  std::string topic_name(TopicKind kind) const;  // hilnet/<instance>/<kind>, as on Fast DDS
  // e, or SecurityRefused when DDS-Security's permissions refuse `what`.
  dds_entity_t permitted(dds_entity_t e, const std::string& what) const;

  DdsOptions options_;
  dds_entity_t participant_ = 0;
  dds_entity_t topics_[kTopicKinds] = {};
};

// Not real-time safe: throws std::runtime_error naming what failed and Cyclone's reason.
dds_entity_t checked(dds_entity_t e, const std::string& what);

// The oldest valid sample of a fixed-size type, copied into w; its writer in
// `writer` when asked. Real-time safe.
template <typename Wire>
bool take_fixed(dds_entity_t reader, Wire& w, dds_instance_handle_t* writer = nullptr) noexcept {
  void* samples[1] = {&w};
  dds_sample_info_t info;
  while (dds_take(reader, samples, &info, 1, 1) == 1) {
    if (!info.valid_data) continue;
    if (writer != nullptr) *writer = info.publication_handle;
    return true;
  }
  return false;
}

// from_wire that reports whether the sample was acceptable.
template <typename Wire, typename Domain>
bool from_wire_checked(const Wire& w, Domain& out) {
  if constexpr (std::is_same_v<decltype(from_wire(w, out)), bool>) {
    return from_wire(w, out);
  } else {
    from_wire(w, out);
    return true;
  }
}

// The oldest valid sample of a type with strings or sequences, read on loan
// and mapped to its domain frame; false when none (or `accept` refused it).
// Not real-time safe.
template <typename Wire, typename Domain>
bool take_loaned(dds_entity_t reader, Domain& out, dds_instance_handle_t* writer = nullptr) {
  while (true) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    if (dds_take(reader, samples, &info, 1, 1) != 1) return false;
    struct Loan {  // returned however the mapping ends (it may throw bad_alloc)
      dds_entity_t reader;
      void** samples;
      ~Loan() { dds_return_loan(reader, samples, 1); }
    } loan{reader, samples};
    if (info.valid_data && from_wire_checked(*static_cast<const Wire*>(samples[0]), out)) {
      if (writer != nullptr) *writer = info.publication_handle;
      return true;
    }
  }
}

// The participant (GUID) a matched writer belongs to. Not real-time safe.
bool writer_participant(dds_entity_t reader, dds_instance_handle_t writer, dds_guid_t& participant);

}  // namespace hilnet::cyclonedds
