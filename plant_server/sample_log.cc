#include "plant_server/sample_log.h"

#include <cstdio>
#include <stdexcept>

namespace hilnet {

namespace {
std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::vector<std::string> sample_columns(const PlantModel& model, const PlantDescriptor& d) {
  std::vector<std::string> cols{"t_s"};
  for (const auto& m : d.measurements) cols.push_back("reference_" + m.name + "_" + lower(m.unit));
  for (const auto& m : d.measurements) cols.push_back(m.name + "_" + lower(m.unit));
  for (const auto& m : d.measurements) cols.push_back(m.name + "_counts");
  for (const auto& t : model.truth_names()) cols.push_back(t);
  for (const auto& c : d.commands) cols.push_back(c.name + "_commanded_" + lower(c.unit));
  for (const auto& c : d.commands) cols.push_back(c.name + "_applied_" + lower(c.unit));
  for (std::size_t j = 0; j < kMaxSignals; ++j) cols.push_back("controller_signal_" + std::to_string(j));
  cols.push_back("latency_us");
  cols.push_back("publish_lag_us");
  cols.push_back("safe_state");
  cols.push_back("contact");
  return cols;
}

void write_samples_csv(const PlantSession& session, const PlantDescriptor& d, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  const auto cols = sample_columns(session.model(), d);
  for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(f, "%s%s", i ? "," : "", cols[i].c_str());
  std::fputc('\n', f);
  const std::size_t nm = d.measurements.size(), nc = d.commands.size();
  const std::size_t nt = session.model().truth_names().size();
  for (uint64_t k = session.first_logged_sample(); k < session.samples_taken(); ++k) {
    const SampleRecord& r = session.logged(k);
    const bool answered = r.latency_ns >= 0;
    std::fprintf(f, "%.9g", r.t_s);
    for (std::size_t j = 0; j < nm; ++j) {
      if (answered && j < kMaxReferences) std::fprintf(f, ",%.9g", r.reference[j]);
      else std::fputs(",", f);
    }
    for (std::size_t j = 0; j < nm; ++j) {
      std::fprintf(f, ",%.9g", (r.counts[j] - d.measurements[j].offset_counts) * d.measurements[j].si_per_count);
    }
    for (std::size_t j = 0; j < nm; ++j) std::fprintf(f, ",%d", r.counts[j]);
    for (std::size_t j = 0; j < nt; ++j) std::fprintf(f, ",%.9g", r.truth[j]);
    for (std::size_t j = 0; j < nc; ++j) {
      if (answered) std::fprintf(f, ",%.9g", r.commanded[j]);
      else std::fputs(",", f);
    }
    for (std::size_t j = 0; j < nc; ++j) {
      if (answered) std::fprintf(f, ",%.9g", r.applied[j]);
      else std::fputs(",", f);
    }
    for (std::size_t j = 0; j < kMaxSignals; ++j) {
      if (answered) std::fprintf(f, ",%.9g", r.signals[j]);
      else std::fputs(",", f);
    }
    if (answered) std::fprintf(f, ",%.3f", static_cast<double>(r.latency_ns) * 1e-3);
    else std::fputs(",", f);
    std::fprintf(f, ",%.3f", static_cast<double>(r.publish_lag_ns) * 1e-3);
    std::fprintf(f, ",%d,%d\n", (r.flags & kFlagSafeState) ? 1 : 0, (r.flags & kFlagContact) ? 1 : 0);
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot finish writing " + path);
}

}  // namespace hilnet
