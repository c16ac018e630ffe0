#include "deploy/cli/scope_http_limits.h"

#include <chrono>

namespace hilnet {

bool same_token(const std::string& given, const std::string& token) {
  // Every byte of the token is compared whatever the first difference; a
  // length mismatch costs the same as a match.
  unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (std::size_t i = 0; i < token.size(); ++i) diff |= static_cast<unsigned char>(token[i] ^ (i < given.size() ? given[i] : 0));
  return diff == 0 && !token.empty();
}

bool carries_token(const httplib::Request& req, const std::string& token) {
  if (req.has_header("X-Hilnet-Token")) return same_token(req.get_header_value("X-Hilnet-Token"), token);
  return req.path == "/api/stream" && req.has_param("token") && same_token(req.get_param_value("token"), token);
}

std::optional<Refusal> refuse_body(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return Refusal{411, "hilnet scope: a body needs a Content-Length (no chunks)\n"};
  if (!req.has_header("Content-Length")) {
    // httplib reads the body of these until the peer closes when no length is given.
    const bool has_body_without_length = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                                         req.method == "PRI";
    if (has_body_without_length) return Refusal{411, "hilnet scope: a body needs a Content-Length\n"};
    return std::nullopt;  // no body to read
  }
  const std::string length = req.get_header_value("Content-Length");
  if (length.empty() || length.size() > 6 || length.find_first_not_of("0123456789") != std::string::npos ||
      std::stoul(length) > kMaxBodyBytes)
    return Refusal{413, "hilnet scope: a body is at most 4096 bytes\n"};
  // At most kMaxBodyBytes, which httplib reads before the route refuses what
  // it need not (no token: 403; no such route: 404). Refused here, unread,
  // it would be in the socket when the connection closes, and the client
  // would get a reset instead of its answer.
  return std::nullopt;
}

bool answered_refusal(const httplib::Request& req, httplib::Response& res) {
  const std::optional<Refusal> r = refuse_body(req);
  if (!r) return false;
  res.status = r->status;
  res.set_content(r->text, "text/plain");
  return true;
}

bool StreamSlots::take(bool tokened) {
  std::atomic<int>& open = tokened ? token_holder_ : anyone_;
  const int cap = tokened ? kStreamsForTheTokenHolder : kStreamsForAnyone;
  if (open.fetch_add(1) < cap) return true;
  open.fetch_sub(1);
  return false;
}

void StreamSlots::give_back(bool tokened) { (tokened ? token_holder_ : anyone_).fetch_sub(1); }

BoundedTaskQueue::BoundedTaskQueue(std::size_t workers, std::size_t queued) : capacity_(queued) {
  for (std::size_t i = 0; i < workers; ++i) workers_.emplace_back([this] { work(); });
}

void BoundedTaskQueue::enqueue(std::function<void()> fn) {
  std::unique_lock lock(mutex_);
  slot_free_.wait(lock, [&] { return jobs_.size() < capacity_ || shutting_down_; });
  if (shutting_down_) return;  // the server is stopping: its sockets close with it
  jobs_.push_back(std::move(fn));
  job_ready_.notify_one();
}

void BoundedTaskQueue::shutdown() {
  {
    std::lock_guard lock(mutex_);
    shutting_down_ = true;
  }
  job_ready_.notify_all();
  slot_free_.notify_all();
  for (auto& w : workers_) w.join();
}

void BoundedTaskQueue::work() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      job_ready_.wait(lock, [&] { return !jobs_.empty() || shutting_down_; });
      if (jobs_.empty()) return;  // shutting down with nothing left
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    slot_free_.notify_one();
    job();
  }
}

void bound_scope_server(httplib::Server& server) {
  server.new_task_queue = [] { return new BoundedTaskQueue(kWorkers, kQueuedConnections); };
  server.set_read_timeout(kRequestTimeoutS, 0);
  server.set_keep_alive_timeout(kRequestTimeoutS);
  server.set_payload_max_length(kMaxBodyBytes);
  // One request per connection: httplib closes a kept-alive connection only
  // when the request asks it to, so the unread body of a refused request
  // would be parsed as the next requests.
  server.set_keep_alive_max_count(1);
  // Never invite a body before it is checked (the page sends no Expect).
  server.set_expect_100_continue_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_content("hilnet scope: no Expect\n", "text/plain");
    return 417;
  });
}

}  // namespace hilnet
