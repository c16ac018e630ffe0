// hilnet echo: the samples of one topic of a running plant, decoded, one YAML
// document each, as `ros2 topic echo` prints them. Measurements and commands
// are decoded with the plant's descriptor (channel names, units, counts to
// SI). A read-only participant (the monitor role under security). Not
// real-time safe; on a 5 kHz topic it prints 5000 documents a second.
#pragma once

#include "run/scenario.h"
#include "transport/dds_options.h"
#include "transport/transport.h"

#include <atomic>
#include <string>

namespace hilnet {

struct EchoOptions {
  std::string plant = "bearing";  // the plant's instance name
  TopicKind topic = TopicKind::kTelemetry;
  int domain = 0;
  TransportKind transport = TransportKind::kFastDds;
  std::string security_dir;
  std::string identity = "monitor";
  long count = 0;            // stop after this many samples (0: until stopped)
  double idle_exit_s = 5.0;  // stop when nothing arrives for this long (0: never)
};

// "measurement" or "hilnet/INSTANCE/measurement" -> the topic (and the
// instance); throws ConfigError naming the word and the topics there are.
void parse_echo_topic(const std::string& word, EchoOptions& o);

// One sample as a YAML document ("---" first). With a descriptor, counts and
// values carry their channel's name and unit.
std::string echo_text(const TopicSample& sample, const PlantDescriptor* descriptor);

// Prints until `stop`, --count samples or idle_exit_s of silence; returns the
// process exit code (1: nothing arrived).
int run_echo(const EchoOptions& o, const std::atomic<bool>& stop);

}  // namespace hilnet
