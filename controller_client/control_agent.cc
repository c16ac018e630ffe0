#include "controller_client/control_agent.h"

#include "common/config_node.h"
#include "common/percentile.h"
#include "common/realtime_thread.h"
#include "common/yaml_json.h"
#include "controller_client/controller_config.h"

#include <algorithm>
#include <sstream>
#include <thread>

namespace hilnet {

namespace {
constexpr double kPostWindowS = 2.0;  // role changes go to the loop this far ahead of their sample
// What the wire can make the agent keep is bounded. A peer claiming more
// than this strength is heard as this much, so that outbidding it never
// wraps to 0; names beyond kMaxPeers are not kept.
constexpr uint32_t kStrongestHeard = 1u << 31;
constexpr std::size_t kMaxPeers = 64;
constexpr std::size_t kMaxWaiting = 64;    // requests from the wire waiting for their sample, beside the scheduled
constexpr std::size_t kMaxHandled = 1024;  // the record of handled requests (controller_stats.json)
constexpr double kMaxLeadS = 3600.0;       // a request further ahead of the loop than this is refused
}  // namespace

ControlAgent::ControlAgent(AgentSettings settings, ControllerEndpoint& endpoint, ControlBoard& board,
                           const PlantDescriptor& plant, std::unique_ptr<ControllerCore> initial)
    : settings_(std::move(settings)),
      endpoint_(endpoint),
      board_(board),
      plant_(plant),
      current_(std::move(initial)),
      current_settings_(settings_.settings),
      current_params_(settings_.params),
      waiting_(settings_.scheduled),
      start_ns_(monotonic_ns()) {
  peer_strengths_[settings_.name] = settings_.strength;
  board_.strength.store(settings_.strength);
}

ControlAgent::~ControlAgent() = default;

uint32_t ControlAgent::strongest_known() const {
  uint32_t s = settings_.strongest_configured;
  for (const auto& [name, strength] : peer_strengths_) s = std::max(s, strength);
  return s;
}

void ControlAgent::run(const std::atomic<bool>& stop) {
  double next_status_s = 0.0;
  while (!stop.load()) {
    const uint64_t seq = board_.last_seq.load();
    const uint64_t now_seq = seq == kNoSeq ? 0 : seq;
    ControllerStatus peer;
    while (endpoint_.take_controller_status(peer)) {
      if (peer_strengths_.size() < kMaxPeers || peer_strengths_.count(peer.name) != 0) {
        peer_strengths_[peer.name] = std::min(peer.strength, kStrongestHeard);
      }
    }
    ControlRequest r;
    while (endpoint_.take_control_request(r)) {
      const bool mine = r.target == settings_.name;
      if (!mine && r.action != ControlRequest::Action::kActivate) continue;
      const auto lead = static_cast<uint64_t>(kMaxLeadS * settings_.sample_rate_hz);
      const char* refusal = r.at_seq > now_seq + lead      ? "refused: at_seq is more than an hour ahead of the plant"
                            : waiting_.size() >= kMaxWaiting + settings_.scheduled.size()
                                ? "refused: too many requests waiting for their sample"
                                                             : nullptr;
      if (refusal != nullptr) {
        if (mine) note_handled(r, refusal, board_.last_seq.load(), 0.0);
        continue;
      }
      received_at_seq_[r.id] = board_.last_seq.load();
      waiting_.push_back(r);
    }
    prepare_due(now_seq);
    collect_retired();
    const double now_s = static_cast<double>(monotonic_ns() - start_ns_) * 1e-9;
    if (now_s >= next_status_s) {
      publish_status();
      next_status_s = now_s + settings_.status_period_s;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  publish_status();
}

void ControlAgent::prepare_due(uint64_t now_seq) {
  const auto window = static_cast<uint64_t>(kPostWindowS * settings_.sample_rate_hz);
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    // One set of new parameters at a time: a later one waits for the loop
    // to take the one before.
    // A cold activation brings a law of its own: it waits for those, and
    // they for it.
    const bool cold = it->action == ControlRequest::Action::kActivate && it->target == settings_.name && it->args == kActivateCold;
    const bool blocked = (it->action == ControlRequest::Action::kSet && (board_.core_pending() || cold_core_)) ||
                         (cold && (posted_ || cold_core_));
    if (it->at_seq <= now_seq + window && !blocked) {
      handle(*it, now_seq);
      it = waiting_.erase(it);
    } else {
      ++it;
    }
  }
}

void ControlAgent::handle(const ControlRequest& r, uint64_t now_seq) {
  const bool mine = r.target == settings_.name;
  std::string result = "ok";
  double design_us = 0.0;
  const auto role = static_cast<ControllerRole>(board_.role.load());
  switch (r.action) {
    case ControlRequest::Action::kActivate:
      if (!activate_args_valid(r.args)) {
        if (!mine) {
          received_at_seq_.erase(r.id);
          return;  // the target refuses it; nobody hands over
        }
        result = "refused: activate takes bumpless=on or " + std::string(kActivateCold) + ", not '" + r.args.substr(0, 64) + "'";
        break;
      }
      if (!mine) {
        // Whoever is active at that sample hands over (the loop checks), to
        // a controller it knows: a scheduled swap's, or one whose status it
        // heard. An activation of a name nobody has would leave the plant
        // without an owner.
        const bool known = peer_strengths_.count(r.target) != 0 ||
                           std::any_of(settings_.scheduled.begin(), settings_.scheduled.end(),
                                       [&](const ControlRequest& s) { return s.id == r.id; });
        if (known) board_.post_role_change({r.at_seq, r.previous, /*only_if_active=*/true});
        received_at_seq_.erase(r.id);
        return;
      }
      // A higher strength than every other controller, so the plant takes
      // this controller's commands from its first one after at_seq. A
      // scheduled swap's is fixed by its place in the schedule (ids 1, 2, ...),
      // so every controller agrees without hearing the others' statuses; a
      // live request outbids every strength heard. A scheduled swap is posted
      // even to the controller active now: an earlier swap may hand control
      // away before this one's sample.
      try {
        const bool scheduled = std::any_of(settings_.scheduled.begin(), settings_.scheduled.end(),
                                           [&](const ControlRequest& s) { return s.id == r.id; });
        if (!scheduled && role == ControllerRole::kActive) {
          result = "already active";
          break;
        }
        settings_.strength = scheduled ? std::max(settings_.strongest_configured + static_cast<uint32_t>(r.id),
                                                  settings_.strength + 1)
                                       : strongest_known() + 1;
        endpoint_.set_ownership_strength(settings_.strength);  // for dds.command_qos: failover
        peer_strengths_[settings_.name] = settings_.strength;
        // Without bumpless transfer: a fresh law, built here off the loop,
        // goes with the change; the loop decides at the sample whether it
        // takes over (not if this controller is active by then). Posted
        // last, so that nothing after it can fail.
        RoleChange change{r.at_seq, ControllerRole::kActive, false, settings_.strength};
        if (r.args == kActivateCold) {
          try {
            cold_core_ = std::make_unique<ControllerCore>(current_settings_, plant_);
            change.fresh = cold_core_.get();
          } catch (const std::exception& e) {
            result = std::string("ok, with bumpless transfer: a fresh law could not be built: ") + e.what();
          }
        }
        if (!board_.post_role_change(change)) {
          cold_core_.reset();
          result = "too many pending role changes";
        }

      } catch (const std::exception& e) {
        result = e.what();
      }
      break;
    case ControlRequest::Action::kStandby:
    case ControlRequest::Action::kShadow:
    case ControlRequest::Action::kExit: {
      const ControllerRole to = r.action == ControlRequest::Action::kStandby  ? ControllerRole::kStandby
                                : r.action == ControlRequest::Action::kShadow ? ControllerRole::kShadow
                                                                              : ControllerRole::kExiting;
      if (!board_.post_role_change({std::max(r.at_seq, now_seq), to, false})) result = "too many pending role changes";
      break;
    }
    case ControlRequest::Action::kSet: {
      const int64_t t0 = monotonic_ns();
      result = retune(r.args, r.at_seq);
      design_us = static_cast<double>(monotonic_ns() - t0) * 1e-3;
      break;
    }
  }
  const auto received = received_at_seq_.find(r.id);
  const uint64_t received_at = received == received_at_seq_.end() ? kNoSeq : received->second;
  if (received != received_at_seq_.end()) received_at_seq_.erase(received);
  note_handled(r, result, received_at, design_us);
}

void ControlAgent::note_handled(const ControlRequest& r, const std::string& result, uint64_t received_at_seq,
                                double design_us) {
  last_request_id_ = r.id;
  last_result_ = result;
  if (handled_.size() < kMaxHandled) handled_.push_back({r, result, received_at_seq, design_us});
  publish_status();
}

std::string ControlAgent::retune(const std::string& args, uint64_t at_seq) {
  if (posted_) return "refused: the previous parameters have not taken effect yet";
  nlohmann::json params = current_params_;
  std::istringstream words(args);
  std::string word;
  int pairs = 0;
  try {
    while (words >> word) {
      const auto eq = word.find('=');
      if (eq == std::string::npos || eq == 0) return "refused: '" + word + "' is not key=value";
      const std::string key = word.substr(0, eq);
      if (const std::string why = tuning_problem(params, key); !why.empty()) {
        return "refused: " + key + ": " + why + " in " + current_settings_.file;
      }
      const nlohmann::json value = parse_scalar(word.substr(eq + 1));
      if (!value.is_number() && !value.is_boolean()) return "refused: " + key + ": expected a number, got " + value.dump();
      set_dotted(params, key, value);
      ++pairs;
    }
    if (pairs == 0) return "refused: nothing to set";
    ControllerSettings next = current_settings_;
    parse_controller_params(ConfigNode(&params, current_settings_.file, ""), next);
    next.reference = current_settings_.reference;
    next.controller_id = current_settings_.controller_id;
    // The same law and the same code, whatever the keys said.
    if (next.type != current_settings_.type || next.name != current_settings_.name ||
        next.sample_rate_hz != current_settings_.sample_rate_hz || next.user.path != current_settings_.user.path ||
        next.user.class_name != current_settings_.user.class_name) {
      return "refused: the request would change the law itself";
    }
    auto core = std::make_unique<ControllerCore>(next, plant_);  // designs here, off the loop
    if (!board_.post_core(core.get(), at_seq)) return "refused: the loop has not taken the previous parameters";
    posted_ = std::move(core);
    current_settings_ = next;
    current_params_ = params;
    return "ok";
  } catch (const std::exception& e) {
    return std::string("refused: ") + e.what();  // the old parameters keep running
  }
}

void ControlAgent::collect_retired() {
  if (ControllerCore* old = board_.take_retired()) {
    // Replaced by new parameters, or by a cold activation's fresh law; or
    // that fresh law itself, unused.
    if (old == current_.get()) current_ = posted_ ? std::move(posted_) : std::move(cold_core_);
    else if (old == cold_core_.get()) cold_core_.reset();
  }
}

void ControlAgent::publish_status() {
  ControllerStatus s;
  s.name = settings_.name;
  s.controller_id = settings_.settings.controller_id;
  s.role = static_cast<ControllerRole>(board_.role.load());
  s.strength = settings_.strength;
  s.steps = board_.steps.load();
  const std::size_t n = static_cast<std::size_t>(std::min<uint64_t>(s.steps, ControlBoard::kStepWindow));
  std::vector<int32_t> window(n);
  for (std::size_t i = 0; i < n; ++i) window[i] = board_.step_ns(i);
  std::sort(window.begin(), window.end());
  auto pct = [&](double q) { return n == 0 ? 0.0 : window[nearest_rank_index(q, n)] * 1e-3; };
  s.step_p50_us = pct(0.5);
  s.step_p99_us = pct(0.99);
  s.step_max_us = pct(1.0);
  const int64_t last = board_.last_sample_wall_ns.load();
  s.last_sample_age_s = last == 0 ? -1.0 : static_cast<double>(monotonic_ns() - last) * 1e-9;
  s.last_seq = board_.last_seq.load();
  s.request_id = last_request_id_;
  s.request_result = last_result_;
  endpoint_.publish_controller_status(s);
}

}  // namespace hilnet
