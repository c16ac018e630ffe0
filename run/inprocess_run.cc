#include "run/inprocess_run.h"

#include "common/realtime_thread.h"
#include "plant_server/plant_report.h"
#include "plant_server/sample_log.h"

#include <fstream>

namespace hilnet {

InprocessResult run_inprocess(const Scenario& s, const std::string& out_dir, bool write_csv) {
  const std::unique_ptr<PlantModel> model = make_plant(s);
  const PlantModel& plant = *model;
  PlantSession session(plant, s.session);
  const PlantDescriptor d = plant.descriptor(s.instance, s.sample_rate_hz);
  ControllerCore core(s.controller(), d);
  InProcessPeer peer(core);
  std::atomic<bool> stop{false};
  const int64_t loop_start_ns = monotonic_ns();
  run_lockstep(session, peer, s.lockstep, s.link, stop);
  const double loop_wall_s = static_cast<double>(monotonic_ns() - loop_start_ns) * 1e-9;
  InprocessResult result;
  if (write_csv) write_samples_csv(session, d, out_dir + "/samples.csv");
  else result.samples = sample_columns_in_memory(session, d);
  nlohmann::json stats = plant_stats_json(session, d, nullptr);
  stats["loop_wall_s"] = loop_wall_s;
  std::ofstream(out_dir + "/plant_stats.json") << stats.dump(2) << "\n";
  nlohmann::json c = {{"controller", s.controller().name}, {"steps", peer.steps()}, {"plant_finished", true}};
  if (!peer.failure().empty()) c["law_failure"] = {{"at_seq", peer.failed_at_seq()}, {"error", peer.failure()}};
  std::ofstream(out_dir + "/controller_stats.json") << c.dump(2) << "\n";
  if (!peer.failure().empty()) {
    result.failure = s.controller().name + ": control law failed at sample " + std::to_string(peer.failed_at_seq()) +
                     ": " + peer.failure();
  }
  return result;
}

}  // namespace hilnet
