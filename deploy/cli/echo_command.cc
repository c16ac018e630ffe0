#include "deploy/cli/echo_command.h"

#include "common/config_node.h"
#include "common/untrusted_text.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/fastdds_transport.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

namespace hilnet {

namespace {

constexpr TopicKind kTopics[] = {TopicKind::kMeasurement,      TopicKind::kCommand,        TopicKind::kDescriptor,
                                 TopicKind::kStatus,           TopicKind::kControllerStatus, TopicKind::kControlRequest,
                                 TopicKind::kTelemetry};

const char* state_name(PlantState s) {
  switch (s) {
    case PlantState::kStarting: return "starting";
    case PlantState::kRunning: return "running";
    case PlantState::kSafe: return "safe";
    case PlantState::kFinished: return "finished";
  }
  return "?";
}

// A string from the wire as YAML reads it back, quoted (common/untrusted_text.h).
std::string quoted(const std::string& s) { return untrusted::for_yaml_quoted(s); }

// A channel name or unit from the wire as a key or a comment: as it is when
// it is a plain word, quoted otherwise.
std::string word(const std::string& s) {
  const bool plain = !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  });
  return plain ? s : quoted(s);
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// "coil1_current: 1.25 # A" per channel, or "- 1.25" without a descriptor.
void channels(std::ostringstream& os, const char* key, std::size_t count, const double* values,
              const std::vector<ChannelDescriptor>* names) {
  os << key << ":\n";
  for (std::size_t j = 0; j < count; ++j) {
    if (names != nullptr && j < names->size()) {
      os << "  " << word((*names)[j].name) << ": " << number(values[j]) << "  # " << word((*names)[j].unit) << "\n";
    } else {
      os << "  - " << number(values[j]) << "\n";
    }
  }
}

void print(std::ostringstream& os, const Measurement& m, const PlantDescriptor* d) {
  const std::size_t n = std::min<std::size_t>(m.count, kMaxChannels);
  os << "seq: " << m.seq << "\nt_s: " << number(static_cast<double>(m.t_sample_ns) * 1e-9) << "\nmeasured:\n";
  for (std::size_t j = 0; j < n; ++j) {
    if (d != nullptr && j < d->measurements.size()) {
      const ChannelDescriptor& c = d->measurements[j];
      os << "  " << word(c.name) << ": {value: " << number((m.counts[j] - c.offset_counts) * c.si_per_count) << ", counts: " << m.counts[j]
         << "}  # " << word(c.unit) << "\n";
    } else {
      os << "  - {counts: " << m.counts[j] << "}\n";
    }
  }
  std::array<double, kMaxChannels> applied{};
  const std::size_t a = std::min<std::size_t>(m.applied_count, kMaxChannels);
  for (std::size_t j = 0; j < a; ++j) applied[j] = m.applied[j];
  channels(os, "applied", a, applied.data(), d != nullptr ? &d->commands : nullptr);
  os << "applied_seq: " << (m.applied_seq == kNoSeq ? std::string("none") : std::to_string(m.applied_seq))
     << "\napplied_controller_id: " << m.applied_controller_id << "\nflags: [";
  std::string flags;
  for (const auto& [bit, name] : {std::pair{kFlagSafeState, "safe_state"}, std::pair{kFlagContact, "contact"},
                                  std::pair{kFlagWarmup, "warmup"}}) {
    if ((m.flags & bit) != 0) flags += (flags.empty() ? "" : ", ") + std::string(name);
  }
  os << flags << "]\n";
}

void print(std::ostringstream& os, const Command& c, const PlantDescriptor* d) {
  os << "seq: " << (c.seq == kNoSeq ? std::string("warmup") : std::to_string(c.seq)) << "\ncontroller_id: " << c.controller_id
     << "\nstrength: " << c.strength << "\n";
  channels(os, "values", std::min<std::size_t>(c.count, kMaxChannels), c.values.data(), d != nullptr ? &d->commands : nullptr);
  channels(os, "reference", std::min<std::size_t>(c.reference_count, kMaxReferences), c.reference.data(),
           d != nullptr ? &d->measurements : nullptr);
  channels(os, "signals", std::min<std::size_t>(c.signal_count, kMaxSignals), c.signals.data(), nullptr);
  os << "compute_us: " << number(static_cast<double>(c.compute_ns) * 1e-3) << "\n";
}

void print(std::ostringstream& os, const PlantDescriptor& d, const PlantDescriptor*) {
  os << "plant: " << quoted(d.plant) << "\ninstance: " << quoted(d.instance) << "\nsample_rate_hz: " << number(d.sample_rate_hz) << "\n";
  for (const auto& [key, list] : {std::pair{"measurements", &d.measurements}, std::pair{"commands", &d.commands}}) {
    os << key << ":\n";
    for (const ChannelDescriptor& c : *list) {
      os << "  - {name: " << quoted(c.name) << ", unit: " << quoted(c.unit) << ", si_per_count: " << number(c.si_per_count)
         << ", offset_counts: " << number(c.offset_counts) << ", min_value: " << number(c.min_value)
         << ", max_value: " << number(c.max_value) << ", operating_value: " << number(c.operating_value) << "}\n";
    }
  }
}

void print(std::ostringstream& os, const PlantStatus& s, const PlantDescriptor*) {
  os << "seq: " << s.seq << "\nstate: " << state_name(s.state) << "\nrejected_commands: " << s.rejected_commands
     << "\nclamped_commands: " << s.clamped_commands << "\nstale_commands: " << s.stale_commands
     << "\nwatchdog_trips: " << s.watchdog_trips << "\n";
}

void print(std::ostringstream& os, const ControllerStatus& s, const PlantDescriptor*) {
  os << "name: " << quoted(s.name) << "\ncontroller_id: " << s.controller_id << "\nrole: " << role_name(s.role)
     << "\nstrength: " << s.strength << "\nsteps: " << s.steps << "\nstep_us: {p50: " << number(s.step_p50_us)
     << ", p99: " << number(s.step_p99_us) << ", max: " << number(s.step_max_us) << "}\nlast_sample_age_s: "
     << number(s.last_sample_age_s) << "\nlast_seq: " << (s.last_seq == kNoSeq ? std::string("none") : std::to_string(s.last_seq))
     << "\nrequest_id: " << s.request_id << "\nrequest_result: " << quoted(s.request_result) << "\n";
}

void print(std::ostringstream& os, const ControlRequest& r, const PlantDescriptor*) {
  os << "id: " << r.id << "\ntarget: " << quoted(r.target) << "\naction: " << action_name(r.action)
     << "\nprevious: " << role_name(r.previous) << "\nargs: " << quoted(r.args) << "\nat_seq: " << r.at_seq << "\n";
}

void print(std::ostringstream& os, const Telemetry& t, const PlantDescriptor* d) {
  os << "seq: " << t.seq << "\nsamples_planned: " << t.samples_planned << "\nperiod_s: " << number(t.period_s)
     << "\nstate: " << state_name(t.state) << "\nactive_controller_id: " << t.active_controller_id
     << "\ndeadline_misses: " << t.deadline_misses << "\nsamples_counted: " << t.samples_counted
     << "\nlatency_us: {p50: " << number(t.latency_p50_us) << ", p99: " << number(t.latency_p99_us) << "}\npoints:\n";
  const std::size_t points = std::min<std::size_t>(t.point_count, kTelemetryPoints);
  for (std::size_t p = 0; p < points; ++p) {
    os << "  - {t_s: " << number(t.t_s[p]);
    for (std::size_t j = 0; j < std::min<std::size_t>(t.measured_count, kTelemetryChannels); ++j) {
      const std::string name = d != nullptr && j < d->measurements.size() ? word(d->measurements[j].name) : "measured_" + std::to_string(j);
      os << ", " << name << ": " << number(t.measured[p * kTelemetryChannels + j]);
    }
    os << "}\n";
  }
}

}  // namespace

void parse_echo_topic(const std::string& word, EchoOptions& o) {
  std::string kind = word;
  const std::string prefix = "hilnet/";
  if (word.rfind(prefix, 0) == 0) {
    const std::size_t slash = word.find('/', prefix.size());
    if (slash == std::string::npos) throw ConfigError("topic '" + word + "': expected hilnet/INSTANCE/KIND");
    o.plant = word.substr(prefix.size(), slash - prefix.size());
    kind = word.substr(slash + 1);
    if (const std::string problem = name_problem(o.plant, /*allow_reserved=*/true); !problem.empty()) {
      throw ConfigError("topic '" + word + "': instance '" + o.plant + "': " + problem);
    }
  }
  std::string known;
  for (const TopicKind k : kTopics) {
    if (kind == topic_suffix(k)) {
      o.topic = k;
      return;
    }
    known += (known.empty() ? "" : ", ") + std::string(topic_suffix(k));
  }
  throw ConfigError("topic '" + word + "': not one of hilnet's topics (" + known + ", or hilnet/INSTANCE/one of them)");
}

std::string echo_text(const TopicSample& sample, const PlantDescriptor* descriptor) {
  std::ostringstream os;
  os << "---\n";
  std::visit([&](const auto& s) { print(os, s, descriptor); }, sample);
  return os.str();
}

int run_echo(const EchoOptions& o, const std::atomic<bool>& stop) {
  for (const auto* name : {&o.plant, &o.identity}) {  // names that become topic names and file names
    if (const std::string problem = name_problem(*name, /*allow_reserved=*/true); !problem.empty()) {
      std::fprintf(stderr, "hilnet echo: '%s': %s\n", name->c_str(), problem.c_str());
      return 2;
    }
  }
  DdsOptions dds;
  dds.domain_id = o.domain;
  dds.instance = o.plant;
  if (!o.security_dir.empty()) {
    dds.security_dir = o.security_dir;
    dds.identity = o.identity;
  }
  std::unique_ptr<TopicTap> tap;
  try {
    tap = o.transport == TransportKind::kCycloneDds ? cyclonedds::make_topic_tap(dds, o.topic) : fastdds::make_topic_tap(dds, o.topic);
  } catch (const SecurityRefused& e) {
    std::fprintf(stderr, "hilnet echo: %s (reading a plant's topics needs a monitor identity)\n", e.what());
    return 1;
  }
  PlantDescriptor descriptor;
  bool have_descriptor = false;
  if (named_by_descriptor(o.topic)) {
    // A moment for the descriptor (kept for late joiners), so that the first
    // samples print with their channels' names.
    for (int i = 0; i < 60 && !stop.load() && !(have_descriptor = tap->take_descriptor(descriptor)); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  long printed = 0;
  auto last_heard = std::chrono::steady_clock::now();
  while (!stop.load() && (o.count == 0 || printed < o.count)) {
    if (!tap->wait(0.1)) {
      const double quiet_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_heard).count();
      if (o.idle_exit_s > 0 && quiet_s > o.idle_exit_s) break;
    }
    have_descriptor = tap->take_descriptor(descriptor) || have_descriptor;
    TopicSample sample;
    while ((o.count == 0 || printed < o.count) && tap->take(sample)) {
      std::fputs(echo_text(sample, have_descriptor ? &descriptor : nullptr).c_str(), stdout);
      ++printed;
      last_heard = std::chrono::steady_clock::now();
    }
    std::fflush(stdout);
  }
  if (printed == 0) {
    std::fprintf(stderr, "hilnet echo: nothing on %s on domain %d%s\n", topic_name(o.plant, o.topic).c_str(), o.domain,
                 o.security_dir.empty() ? " (a secured run answers only with --security-dir DIR)" : "");
    return 1;
  }
  return 0;
}

}  // namespace hilnet
