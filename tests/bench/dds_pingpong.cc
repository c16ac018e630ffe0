// Bare Fast DDS ping-pong with hilnet's own wire types (Measurement out, Command
// back) and QoS-free defaults apart from best effort / keep last 1: the floor
// under hilnet's loop latency, measured on the same machine in the same run.
//
//   dds_pingpong --samples 20000 [--wake listener|wait] [--domain N] [--period-us 200] [--spin-us 50]
//
// The ping side forks the pong side and sends a Measurement at every tick of
// the period, paced as the plant paces its samples (wait, then spin the last
// spin-us), whether or not the last echo came back. It reports round-trip
// percentiles and over_period_rate: the fraction of ticks whose echo did not
// come back within one period (or at all), which is the bare transport's
// deadline-miss rate, comparable to the loop's deadline_miss_rate.
#include "common/percentile.h"
#include "common/realtime_thread.h"
#include "hilnet_typesPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace fdds = eprosima::fastdds::dds;
using hilnet::monotonic_ns;

namespace {

struct Side {
  fdds::DomainParticipant* participant = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
};

template <typename Out, typename In>
Side make_side(int domain, const char* out_topic, const char* in_topic, fdds::DataReaderListener* listener) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  f->load_XML_profiles_file(HILNET_DEFAULT_DDS_PROFILE);
  fdds::DomainParticipantQos pq;
  f->get_participant_qos_from_profile("hilnet_loopback", pq);
  Side s;
  s.participant = f->create_participant(domain, pq);
  fdds::TypeSupport tout(new Out()), tin(new In());
  tout.register_type(s.participant);
  tin.register_type(s.participant);
  auto* to = s.participant->create_topic(out_topic, tout.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* ti = s.participant->create_topic(in_topic, tin.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  wq.history().depth = 1;
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  rq.history().depth = 1;
  s.writer = s.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(to, wq);
  s.reader = s.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)
                 ->create_datareader(ti, rq, listener, listener ? fdds::StatusMask::data_available() : fdds::StatusMask::none());
  return s;
}

void destroy(Side& s) {
  s.participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(s.participant);
}

bool matched(const Side& s) {
  fdds::PublicationMatchedStatus p;
  fdds::SubscriptionMatchedStatus r;
  s.writer->get_publication_matched_status(p);
  s.reader->get_subscription_matched_status(r);
  return p.current_count > 0 && r.current_count > 0;
}

// Pong: answer every Measurement with a Command of the same seq.
class Echo : public fdds::DataReaderListener {
 public:
  fdds::DataWriter* writer = nullptr;
  std::atomic<int64_t> last_ns{0};
  void on_data_available(fdds::DataReader* r) override { answer(r); }
  void answer(fdds::DataReader* r) {
    hilnet::wire::Measurement m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      hilnet::wire::Command c;
      c.seq(m.seq());
      c.count(2);
      writer->write(&c);
      last_ns = monotonic_ns();
    }
  }
};

int run_pong(int domain, bool listener_mode) {
  Echo echo;
  echo.last_ns = monotonic_ns();
  Side s = make_side<hilnet::wire::CommandPubSubType, hilnet::wire::MeasurementPubSubType>(
      domain, "pp/command", "pp/measurement", listener_mode ? &echo : nullptr);
  echo.writer = s.writer;
  // Idle exit: three seconds without a ping ends the pong.
  while (monotonic_ns() - echo.last_ns < 3'000'000'000LL) {
    if (listener_mode) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } else if (s.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50'000'000))) {
      echo.answer(s.reader);
    }
  }
  destroy(s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 20000, domain = 150, period_us = 200, spin_us = 50;
  std::string wake = "wait";
  bool pong = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--samples" && i + 1 < argc) samples = std::atoi(argv[++i]);
    else if (a == "--domain" && i + 1 < argc) domain = std::atoi(argv[++i]);
    else if (a == "--wake" && i + 1 < argc) wake = argv[++i];
    else if (a == "--period-us" && i + 1 < argc) period_us = std::atoi(argv[++i]);
    else if (a == "--spin-us" && i + 1 < argc) spin_us = std::atoi(argv[++i]);
    else if (a == "--pong") pong = true;
    else {
      std::fprintf(stderr, "dds_pingpong: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (wake != "wait" && wake != "listener") {
    std::fprintf(stderr, "dds_pingpong: --wake must be wait or listener, got %s\n", wake.c_str());
    return 2;
  }
  if (pong) return run_pong(domain, wake == "listener");

  const pid_t child = fork();
  if (child == 0) {
    const std::string d = std::to_string(domain);
    execl("/proc/self/exe", argv[0], "--pong", "--domain", d.c_str(), "--wake", wake.c_str(), nullptr);
    _exit(127);
  }
  Side s = make_side<hilnet::wire::MeasurementPubSubType, hilnet::wire::CommandPubSubType>(
      domain, "pp/measurement", "pp/command", nullptr);
  const int64_t give_up = monotonic_ns() + 20'000'000'000LL;
  while (!matched(s) && monotonic_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<double> rtt_us;
  rtt_us.reserve(samples);
  hilnet::wire::Measurement m;
  hilnet::wire::Command c;
  fdds::SampleInfo info;
  // Warm up the paths first (the first writes of a connection are slow).
  for (int i = 0; i < 200; ++i) {
    m.seq(static_cast<uint64_t>(samples) + 1);
    s.writer->write(&m);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (s.reader->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
    }
  }
  // Like the plant: send sample k at its tick whatever happened before, and
  // count it as missed when its echo has not come back by the next tick.
  int lost = 0, over_period = 0;
  const int64_t period_ns = static_cast<int64_t>(period_us) * 1000;
  const int64_t start = monotonic_ns() + 1'000'000;
  std::vector<int64_t> sent(samples, 0);
  std::vector<double> rtt_of(samples, -1.0);
  auto take_echoes = [&] {
    while (s.reader->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || c.seq() >= static_cast<uint64_t>(samples)) continue;
      const auto j = static_cast<std::size_t>(c.seq());
      if (rtt_of[j] < 0) rtt_of[j] = static_cast<double>(monotonic_ns() - sent[j]) * 1e-3;
    }
  };
  for (int k = 0; k < samples; ++k) {
    m.seq(k);
    const int64_t due = start + static_cast<int64_t>(k) * period_ns;
    // Wait for echoes until shortly before the tick, then spin to it, as the plant does.
    while (monotonic_ns() < due - spin_us * 1000) {
      const int64_t left = due - spin_us * 1000 - monotonic_ns();
      if (left > 0 && s.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(left)))) take_echoes();
    }
    while (monotonic_ns() < due) take_echoes();
    sent[k] = monotonic_ns();
    s.writer->write(&m);
  }
  const int64_t drain_until = monotonic_ns() + 50'000'000;
  while (monotonic_ns() < drain_until) {
    if (s.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 10'000'000))) take_echoes();
  }
  for (int k = 0; k < samples; ++k) {
    if (rtt_of[k] < 0) {
      ++lost;
      ++over_period;
      continue;
    }
    rtt_us.push_back(rtt_of[k]);
    if (rtt_of[k] > period_us) ++over_period;
  }
  destroy(s);
  int status = 0;
  waitpid(child, &status, 0);
  std::sort(rtt_us.begin(), rtt_us.end());
  auto pct = [&](double q) { return rtt_us.empty() ? 0.0 : rtt_us[hilnet::nearest_rank_index(q, rtt_us.size())]; };
  std::printf("{\"wake\": \"%s\", \"period_us\": %d, \"samples\": %zu, \"lost\": %d, \"over_period_rate\": %.5f, \"rtt_us\": {\"p50\": %.1f, \"p90\": %.1f, \"p99\": %.1f, \"p999\": %.1f, \"max\": %.1f}}\n",
              wake.c_str(), period_us, rtt_us.size(), lost, static_cast<double>(over_period) / samples, pct(0.5), pct(0.9), pct(0.99), pct(0.999), rtt_us.empty() ? 0.0 : rtt_us.back());
  return lost == samples ? 1 : 0;
}
