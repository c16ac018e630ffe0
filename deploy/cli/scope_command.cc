#include "deploy/cli/scope_command.h"

#include "common/realtime_thread.h"
#include "common/untrusted_text.h"
#include "deploy/cli/control_command.h"
#include "deploy/cli/scope_assets.h"
#include "deploy/cli/scope_http_limits.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/fastdds_transport.h"

#include <fcntl.h>
#include <httplib.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <thread>

namespace hilnet {

namespace {

constexpr std::size_t kKeptPoints = 20000;
constexpr std::size_t kFirstEventPoints = 4000;  // a new page gets the last few seconds
constexpr double kAnswerTimeout_s = 5.0;
constexpr std::size_t kMaxControllers = 64;
constexpr int64_t kSilentNs = 3'000'000'000;

struct Point {
  double t_s = 0.0;
  std::array<double, kTelemetryChannels> measured{}, applied{}, reference{};
};

// What the page is shown: filled by the DDS thread, read by the server's.
class ScopeState {
 public:
  void add(const Telemetry& t) {
    if (!std::isfinite(t.period_s) || t.period_s <= 0.0) return;  // not a plant's (a rogue participant's)
    std::lock_guard lock(mutex_);
    telemetry_ = t;
    telemetry_taken_ns_ = monotonic_ns();
    have_telemetry_ = true;
    for (std::size_t p = 0; p < t.point_count; ++p) {
      if (!std::isfinite(t.t_s[p])) continue;
      Point point;
      point.t_s = t.t_s[p];
      for (std::size_t j = 0; j < kTelemetryChannels; ++j) {
        point.measured[j] = t.measured[p * kTelemetryChannels + j];
        point.applied[j] = t.applied[p * kTelemetryChannels + j];
        point.reference[j] = t.reference[p * kTelemetryChannels + j];
      }
      points_.push_back(point);
      ++points_total_;
      if (points_.size() > kKeptPoints) points_.pop_front();
    }
    changed_.notify_all();
  }
  void add(const ControllerStatus& s) {
    std::lock_guard lock(mutex_);
    // A bounded table: a flood of made-up names cannot grow it.
    if (controllers_.count(s.name) == 0 && controllers_.size() >= kMaxControllers) return;
    controllers_[s.name] = {s, monotonic_ns()};
    changed_.notify_all();
  }
  // Controllers not heard for a while have left (they report a few times a second).
  void forget_silent() {
    std::lock_guard lock(mutex_);
    const int64_t now = monotonic_ns();
    for (auto it = controllers_.begin(); it != controllers_.end();) {
      it = now - it->second.heard_ns > kSilentNs ? controllers_.erase(it) : std::next(it);
    }
  }
  void set(const PlantDescriptor& d) {
    std::lock_guard lock(mutex_);
    descriptor_ = d;
    have_descriptor_ = true;
  }
  void set_steering_refused(std::string why) {
    std::lock_guard lock(mutex_);
    steering_refused_ = std::move(why);
  }
  bool knows_controller(const std::string& name) {
    std::lock_guard lock(mutex_);
    return controllers_.count(name) > 0;
  }
  int controller_count() {
    std::lock_guard lock(mutex_);
    return static_cast<int>(controllers_.size());
  }
  // The sample a role change should happen at, lead_s from now; none
  // without telemetry.
  std::optional<uint64_t> agreed_sample_from_now(double lead_s) {
    std::lock_guard lock(mutex_);
    if (!have_telemetry_) return std::nullopt;
    return agreed_sample(telemetry_.seq, telemetry_taken_ns_, telemetry_.period_s, lead_s);
  }
  std::string steering_refused() {
    std::lock_guard lock(mutex_);
    return steering_refused_;
  }
  // The target's answer to request `id`, once its status carries it.
  std::optional<std::string> wait_answer(const std::string& target, uint64_t id, double timeout_s) {
    std::unique_lock lock(mutex_);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      auto it = controllers_.find(target);
      if (it != controllers_.end() && it->second.status.request_id == id) return it->second.status.request_result;
      if (changed_.wait_until(lock, until) == std::cv_status::timeout) return std::nullopt;
    }
  }
  void log_action(nlohmann::json a) {
    std::lock_guard lock(mutex_);
    actions_.push_back(std::move(a));
    if (actions_.size() > 100) actions_.erase(actions_.begin());
  }

  // The snapshot of /api/state.
  nlohmann::json snapshot() {
    std::lock_guard lock(mutex_);
    return snapshot_locked();
  }
  // Points from index `from` on (the page's cursor), and the snapshot.
  nlohmann::json stream_event(uint64_t& from) {
    std::lock_guard lock(mutex_);
    nlohmann::json e = snapshot_locked();
    const uint64_t first = points_total_ - std::min<uint64_t>(points_.size(), from == 0 ? kFirstEventPoints : kKeptPoints);
    if (from < first) from = first;
    nlohmann::json t = nlohmann::json::array(), measured = nlohmann::json::array(), applied = nlohmann::json::array(),
                   reference = nlohmann::json::array();
    const std::size_t nm = telemetry_.measured_count, na = telemetry_.applied_count, nr = telemetry_.reference_count;
    for (std::size_t j = 0; j < nm; ++j) measured.push_back(nlohmann::json::array());
    for (std::size_t j = 0; j < na; ++j) applied.push_back(nlohmann::json::array());
    for (std::size_t j = 0; j < nr; ++j) reference.push_back(nlohmann::json::array());
    for (uint64_t i = from; i < points_total_; ++i) {
      const Point& p = points_[points_.size() - static_cast<std::size_t>(points_total_ - i)];
      t.push_back(p.t_s);
      for (std::size_t j = 0; j < nm; ++j) measured[j].push_back(p.measured[j]);
      for (std::size_t j = 0; j < na; ++j) applied[j].push_back(p.applied[j]);
      for (std::size_t j = 0; j < nr; ++j) reference[j].push_back(p.reference[j]);
    }
    from = points_total_;
    e["points"] = {{"t_s", t}, {"measured", measured}, {"applied", applied}, {"reference", reference}};
    return e;
  }

 private:
  nlohmann::json snapshot_locked() const {
    const Telemetry& t = telemetry_;
    nlohmann::json controllers = nlohmann::json::array();
    std::string active;
    for (const auto& [name, heard] : controllers_) {
      const ControllerStatus& s = heard.status;
      const bool applied = have_telemetry_ && s.controller_id == t.active_controller_id;
      if (applied) active = name;
      controllers.push_back({{"name", name}, {"id", s.controller_id}, {"role", role_name(s.role)},
                             {"active", s.role == ControllerRole::kActive}, {"applied", applied},
                             {"strength", s.strength}, {"steps", s.steps}, {"step_p50_us", s.step_p50_us},
                             {"step_p99_us", s.step_p99_us}, {"last_request", s.request_result}});
    }
    auto channels = [](const std::vector<ChannelDescriptor>& cs, std::size_t n) {
      nlohmann::json out = nlohmann::json::array();
      for (std::size_t j = 0; j < std::min(n, cs.size()); ++j) out.push_back({{"name", cs[j].name}, {"unit", cs[j].unit}});
      return out;
    };
    const char* state = !have_telemetry_ ? "waiting" : t.state == PlantState::kSafe ? "safe"
                                                   : t.state == PlantState::kFinished ? "finished" : "running";
    return {{"plant", have_descriptor_ ? descriptor_.plant : ""},
            {"instance", have_descriptor_ ? descriptor_.instance : ""},
            {"state", state},
            {"t_s", static_cast<double>(t.seq) * t.period_s},
            {"samples", have_telemetry_ ? t.seq + 1 : 0},
            {"samples_planned", t.samples_planned},
            {"latency_us", {{"p50", t.latency_p50_us}, {"p99", t.latency_p99_us}}},
            {"latency_histogram", {{"bin_us", t.latency_bin_us}, {"counts", t.latency_counts}}},
            {"deadline_misses", t.deadline_misses},
            {"deadline_miss_rate", t.samples_counted > 0 ? static_cast<double>(t.deadline_misses) /
                                                               static_cast<double>(t.samples_counted)
                                                         : 0.0},
            {"active_controller", active},
            {"controllers", controllers},
            {"channels", {{"measured", channels(descriptor_.measurements, t.measured_count)},
                          {"applied", channels(descriptor_.commands, t.applied_count)},
                          {"references", t.reference_count}}},
            {"steering", {{"enabled", steering_refused_.empty()}, {"reason", steering_refused_}}},
            {"actions", actions_}};
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  Telemetry telemetry_;
  int64_t telemetry_taken_ns_ = 0;
  bool have_telemetry_ = false;
  PlantDescriptor descriptor_;
  bool have_descriptor_ = false;
  std::deque<Point> points_;
  uint64_t points_total_ = 0;
  struct Heard {
    ControllerStatus status;
    int64_t heard_ns = 0;
  };
  std::map<std::string, Heard> controllers_;
  std::vector<nlohmann::json> actions_;
  std::string steering_refused_;
};

std::unique_ptr<OperatorEndpoint> make_endpoint(const ScopeOptions& o, bool read_only) {
  DdsOptions dds;
  dds.domain_id = o.domain;
  dds.instance = o.plant;
  if (!o.security_dir.empty()) {
    dds.security_dir = o.security_dir;
    dds.identity = o.identity;
  }
  return o.transport == TransportKind::kCycloneDds ? cyclonedds::make_operator_endpoint(dds, read_only)
                                                   : fastdds::make_operator_endpoint(dds, read_only);
}

// A request from the page: every field checked before it reaches the wire.
struct PageRequest {
  ControlRequest request;
  std::string action;
};

std::optional<PageRequest> parse_page_request(const std::string& body, ScopeState& state, std::string& error) {
  const nlohmann::json j = nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("action") || !j["action"].is_string() || !j.contains("target") ||
      !j["target"].is_string()) {
    error = "a request is {\"action\": ..., \"target\": ...}";
    return std::nullopt;
  }
  PageRequest p;
  p.action = j["action"].get<std::string>();
  if (!parse_action(p.action, p.request.action)) {
    error = "action '" + p.action.substr(0, 40) + "' is not activate, standby, shadow, exit or set";
    return std::nullopt;
  }
  p.request.target = j["target"].get<std::string>();
  if (!state.knows_controller(p.request.target)) {
    error = "no controller named '" + p.request.target.substr(0, 64) + "'";
    return std::nullopt;
  }
  const std::string previous = j.value("previous", std::string("standby"));
  if (previous != "standby" && previous != "shadow" && previous != "exit") {
    error = "previous '" + previous.substr(0, 40) + "' is not standby, shadow or exit";
    return std::nullopt;
  }
  p.request.previous = previous == "exit" ? ControllerRole::kExiting : parse_role(previous);
  const std::string args = j.value("args", std::string());
  static const std::regex kArgs("^[A-Za-z0-9_.]+=[-+A-Za-z0-9_.eE]+( [A-Za-z0-9_.]+=[-+A-Za-z0-9_.eE]+)*$");
  if (p.request.action == ControlRequest::Action::kSet && (args.size() > 256 || !std::regex_match(args, kArgs))) {
    error = "set needs key=value pairs separated by spaces";
    return std::nullopt;
  }
  if (p.request.action == ControlRequest::Action::kSet) p.request.args = args;
  // activate: with (the default) or without bumpless transfer.
  if (j.contains("bumpless") && !j["bumpless"].is_boolean()) {
    error = "bumpless is true or false";
    return std::nullopt;
  }
  if (p.request.action == ControlRequest::Action::kActivate && !j.value("bumpless", true)) p.request.args = kActivateCold;
  return p;
}

// Every request must name this server by an address, not a name: a page of
// another site whose name was pointed at this machine (DNS rebinding) names
// its own host, and is refused before any route.
constexpr const char* kAddressByIp = "hilnet scope: address this server by its IP address (or localhost)\n";

bool addressed_by_ip(const httplib::Request& req, int port) {
  static const std::regex kHost("^(([0-9]{1,3}\\.){3}[0-9]{1,3}|localhost):([0-9]{1,5})$");
  std::smatch m;
  const std::string host = req.get_header_value("Host");
  return std::regex_match(host, m, kHost) && m[3].str() == std::to_string(port);
}

// Steering needs the token the scope printed with its address (only the
// one who started it has it), and from a browser its own origin (no
// request from another site's page).
bool may_steer(const httplib::Request& req, const std::string& token) {
  if (!req.has_header("X-Hilnet-Token") || !carries_token(req, token)) return false;
  const std::string origin = req.get_header_value("Origin");
  return origin.empty() || origin == "http://" + req.get_header_value("Host");
}

}  // namespace

std::string new_scope_token() {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  std::array<unsigned char, 16> bytes{};
  if (!urandom.read(reinterpret_cast<char*>(bytes.data()), bytes.size())) {
    throw std::runtime_error("hilnet scope: cannot read /dev/urandom for its token");
  }
  std::string hex;
  for (unsigned char b : bytes) {
    static const char* kDigits = "0123456789abcdef";
    hex += kDigits[b >> 4];
    hex += kDigits[b & 15];
  }
  return hex;
}

std::string write_new_scope_token(const std::string& path) {
  const std::string token = new_scope_token();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  const bool written = fd >= 0 && ::write(fd, token.data(), token.size()) == static_cast<ssize_t>(token.size());
  if (fd >= 0) ::close(fd);
  if (!written) throw std::runtime_error("cannot write the scope's token to " + path + " (a new file only this user reads)");
  return token;
}

std::string how_to_steer(const std::string& url, const std::string& token_file) {
  return url + " (to steer from the page, open it with ?token= and the contents of " + token_file + ")";
}

void parse_listen_address(const std::string& text, ScopeOptions& o) {
  const auto colon = text.rfind(':');
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  if (colon != std::string::npos) o.address = text.substr(0, colon);
  static const std::regex kAddress("^[0-9]{1,3}(\\.[0-9]{1,3}){3}$");
  static const std::regex kPort("^[0-9]{1,5}$");
  if (!std::regex_match(o.address, kAddress) || !std::regex_match(port, kPort) || std::stoi(port) < 1 ||
      std::stoi(port) > 65535) {
    throw std::invalid_argument("--scope '" + text.substr(0, 64) + "': expected [IPv4:]PORT, e.g. 8080 or 127.0.0.1:8080");
  }
  o.port = std::stoi(port);
}

int run_scope(const ScopeOptions& o, const std::atomic<bool>& stop) {
  ScopeState state;
  std::unique_ptr<OperatorEndpoint> op;
  try {
    op = make_endpoint(o, /*read_only=*/false);
  } catch (const SecurityRefused& e) {
    // A monitor identity watches; steering needs an operator's.
    state.set_steering_refused(std::string(e.what()) + " (steering needs an operator identity)");
    op = make_endpoint(o, /*read_only=*/true);
  }
  std::mutex request_mutex;  // the page's requests, one at a time (the takes are the DDS thread's alone)

  std::atomic<bool> done{false};
  std::thread dds([&] {
    Telemetry t;
    ControllerStatus s;
    PlantDescriptor d;
    while (!done.load()) {
      while (op->take_telemetry(t)) state.add(t);
      while (op->take_controller_status(s)) state.add(s);
      if (op->take_descriptor(d)) state.set(d);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  httplib::Server server;
  const std::string host = o.address + ":" + std::to_string(o.port);
  // A fresh token in a private directory of its own, removed at the end.
  std::string token = o.token, token_file = o.token_file, private_dir;
  if (token.empty()) {
    char dir_template[] = "/tmp/hilnet_scope_XXXXXX";
    if (::mkdtemp(dir_template) == nullptr) {
      std::fprintf(stderr, "hilnet scope: cannot make a private directory for its token in /tmp\n");
      return 2;
    }
    private_dir = dir_template;
    token_file = private_dir + "/token";
    token = write_new_scope_token(token_file);
  }
  struct RemoveWhenDone {
    std::string file, dir;
    void now() {
      if (!dir.empty()) {
        ::unlink(file.c_str());
        ::rmdir(dir.c_str());
        dir.clear();
      }
    }
    ~RemoveWhenDone() { now(); }
  } remove_when_done{token_file, private_dir};
  bound_scope_server(server);
  // Before any route and before any byte of a body: whether its body may be
  // read at all, and who it addresses. The steering POST checks its address
  // itself once its small body is read: refused unread, the client would
  // get a reset for an answer.
  server.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) {
    const bool steering = req.method == "POST" && req.path == "/api/control";
    if (answered_refusal(req, res)) return httplib::Server::HandlerResponse::Handled;
    if (!steering && !addressed_by_ip(req, o.port)) {
      res.status = 403;
      res.set_content(kAddressByIp, "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  StreamSlots streams;
  server.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(std::string(scope_assets::page_html()), "text/html; charset=utf-8");
  });
  server.Get("/uPlot.iife.min.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(std::string(scope_assets::uplot_js()), "application/javascript");
  });
  server.Get("/uPlot.min.css", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(std::string(scope_assets::uplot_css()), "text/css");
  });
  server.Get("/api/state", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(state.snapshot().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
  });
  server.Get("/api/stream", [&](const httplib::Request& req, httplib::Response& res) {
    const bool tokened = carries_token(req, token);
    if (!streams.take(tokened)) {
      res.status = 503;
      res.set_content("hilnet scope: too many pages open\n", "text/plain");
      return;
    }
    auto cursor = std::make_shared<uint64_t>(0);
    const auto opened = std::chrono::steady_clock::now();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider("text/event-stream", [&, cursor, tokened, opened](std::size_t, httplib::DataSink& sink) {
      if (done.load() ||
          (!tokened && std::chrono::steady_clock::now() - opened > std::chrono::duration<double>(kUntokenedStreamS))) {
        sink.done();
        return true;
      }
      // Strings from other participants may be any bytes: replaced, never a throw.
      const std::string event =
          "data: " + state.stream_event(*cursor).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
      if (!sink.write(event.data(), event.size())) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
      return true;
    }, [&, tokened](bool) { streams.give_back(tokened); });
  });
  server.Post("/api/control", [&](const httplib::Request& req, httplib::Response& res) {
    nlohmann::json answer;
    auto reply = [&](int code, const nlohmann::json& body) {
      res.status = code;
      res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
    };
    if (!addressed_by_ip(req, o.port)) {
      res.status = 403;
      return res.set_content(kAddressByIp, "text/plain");
    }
    if (!may_steer(req, token) || req.get_header_value("Content-Type") != "application/json") {
      return reply(403, {{"result", "refused: not from this scope's page (its address with ?token=...)"}});
    }
    if (const std::string why = state.steering_refused(); !why.empty()) return reply(403, {{"result", why}});
    std::string error;
    std::optional<PageRequest> p = parse_page_request(req.body, state, error);
    if (!p) return reply(400, {{"result", error}});
    const std::optional<uint64_t> at_seq = state.agreed_sample_from_now(o.lead_s);  // none: no plausible telemetry
    if (!at_seq) return reply(503, {{"result", "no telemetry from the plant"}});
    p->request.id = static_cast<uint64_t>(monotonic_ns());
    p->request.at_seq = p->request.action == ControlRequest::Action::kSet ? 0 : *at_seq;
    // Only the request writer, while the DDS thread goes on taking (the
    // answer comes back in a status it takes); one request at a time.
    std::lock_guard one_at_a_time(request_mutex);
    const bool sent = op->publish_request(p->request, state.controller_count(), kAnswerTimeout_s);
    const std::optional<std::string> result =
        sent ? state.wait_answer(p->request.target, p->request.id, kAnswerTimeout_s) : std::nullopt;
    answer = {{"action", p->action}, {"target", p->request.target}, {"args", p->request.args},
              {"at_seq", p->request.at_seq}, {"result", result.value_or(sent ? "no answer" : "not acknowledged")}};
    state.log_action(answer);
    // The target and args came from the page, the result from the wire.
    std::fprintf(stderr, "hilnet scope: %s %s%s: %s\n", p->action.c_str(), untrusted::for_terminal(p->request.target).c_str(),
                 untrusted::for_terminal(p->request.args.empty() ? "" : " " + p->request.args).c_str(),
                 untrusted::for_terminal(answer["result"].get<std::string>()).c_str());
    reply(result == "ok" ? 200 : 409, answer);
  });

  if (!server.bind_to_port(o.address.c_str(), o.port)) {
    done.store(true);
    dds.join();
    std::fprintf(stderr, "hilnet scope: cannot listen on %s (in use, or not an address of this machine)\n", host.c_str());
    return 2;
  }
  std::atomic<bool> http_ended{false};
  std::thread http([&] {
    server.listen_after_bind();
    http_ended.store(true);
  });
  while (!server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // stop() needs it running
  std::fprintf(stderr, "hilnet scope: %s; plant %s, domain %d\n", how_to_steer("http://" + host + "/", token_file).c_str(),
               o.plant.c_str(), o.domain);
  while (!stop.load()) {
    state.forget_silent();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  done.store(true);
  server.stop();
  dds.join();
  // httplib 0.11.4 bounds no request's headers in time: a client trickling
  // them holds its worker, and the server's stop waits for every worker.
  // After 3 s the scope leaves without them.
  for (int i = 0; i < 300 && !http_ended.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!http_ended.load()) {
    std::fprintf(stderr, "hilnet scope: connections still open 3 s after the stop; leaving without them\n");
    remove_when_done.now();  // _Exit runs no destructor
    std::fflush(nullptr);
    std::_Exit(0);
  }
  http.join();
  return 0;
}

}  // namespace hilnet
