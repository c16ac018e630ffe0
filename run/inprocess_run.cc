#include "run/inprocess_run.h"

#include "plant_server/plant_report.h"
#include "plant_server/sample_log.h"

#include <fstream>

namespace hilnet {

std::string run_inprocess(const Scenario& s, const std::string& out_dir) {
  const std::unique_ptr<PlantModel> model = make_plant(s);
  const PlantModel& plant = *model;
  PlantSession session(plant, s.session);
  const PlantDescriptor d = plant.descriptor(s.instance, s.sample_rate_hz);
  ControllerCore core(s.controller(), d);
  InProcessPeer peer(core);
  std::atomic<bool> stop{false};
  run_lockstep(session, peer, s.lockstep, s.link, stop);
  write_samples_csv(session, d, out_dir + "/samples.csv");
  std::ofstream(out_dir + "/plant_stats.json") << plant_stats_json(session, nullptr).dump(2) << "\n";
  nlohmann::json c = {{"controller", s.controller().name}, {"steps", peer.steps()}, {"plant_finished", true}};
  if (!peer.failure().empty()) c["law_failure"] = {{"at_seq", peer.failed_at_seq()}, {"error", peer.failure()}};
  std::ofstream(out_dir + "/controller_stats.json") << c.dump(2) << "\n";
  return peer.failure().empty() ? "" : s.controller().name + ": control law failed at sample " + std::to_string(peer.failed_at_seq()) + ": " + peer.failure();
}

}  // namespace hilnet
