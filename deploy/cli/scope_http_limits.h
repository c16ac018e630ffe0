// The scope's HTTP server, bounded (docs/security.md, "The scope"): every
// endpoint it serves, now and later, goes through these rules.
//   - A body is refused before a byte of it is read unless it has a
//     Content-Length of at most kMaxBodyBytes (never chunked); only a POST
//     to /api/control with the scope's token is then acted on.
//   - Live streams: a few for anyone, a few kept for the token's holder,
//     whom the others can never crowd out; an untokened one ends after
//     kUntokenedStreamS (a page reconnects by itself).
//   - One request per connection, and no 100 Continue: a refused body is
//     never read, nor taken for a next request.
//   - A fixed pool of workers and a bounded queue before it: a flood of
//     connections waits in the kernel's backlog, not in memory. Each read
//     of a request has kRequestTimeoutS (httplib 0.11.4 bounds a request's
//     headers neither in size nor in total time: docs/security.md).
//   - The token is compared in constant time.
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace hilnet {

inline constexpr std::size_t kMaxBodyBytes = 4096;
inline constexpr int kStreamsForAnyone = 2;
inline constexpr int kStreamsForTheTokenHolder = 2;
inline constexpr double kUntokenedStreamS = 60.0;
inline constexpr int kRequestTimeoutS = 2;
inline constexpr std::size_t kWorkers = 64;
inline constexpr std::size_t kQueuedConnections = 64;

// `given` equals `token`, in time that depends on the token's length only.
bool same_token(const std::string& given, const std::string& token);

// The token a request carries: the X-Hilnet-Token header, or for a stream
// (an EventSource cannot set headers) its ?token= parameter.
bool carries_token(const httplib::Request& req, const std::string& token);

// Why a request's body may not be read at all (status and text), or nothing.
struct Refusal {
  int status;
  std::string text;
};
std::optional<Refusal> refuse_body(const httplib::Request& req);
// refuse_body as a pre-routing step: true when it answered `res` (the body
// stays unread), false when the request may go on.
bool answered_refusal(const httplib::Request& req, httplib::Response& res);

// The live streams open now, by whether their page holds the token.
class StreamSlots {
 public:
  // A slot, or none: the streams of its kind are all taken.
  bool take(bool tokened);
  void give_back(bool tokened);

 private:
  std::atomic<int> anyone_{0}, token_holder_{0};
};

// httplib's task queue with a fixed pool and a bounded queue: enqueue waits
// while the queue is full, so the accept loop stops taking connections.
class BoundedTaskQueue : public httplib::TaskQueue {
 public:
  BoundedTaskQueue(std::size_t workers, std::size_t queued);
  void enqueue(std::function<void()> fn) override;
  void shutdown() override;

 private:
  void work();
  std::size_t capacity_;
  std::vector<std::thread> workers_;
  std::deque<std::function<void()>> jobs_;
  std::mutex mutex_;
  std::condition_variable job_ready_, slot_free_;
  bool shutting_down_ = false;
};

// Gives `server` the timeouts and the queue above (the body check is the
// scope's pre-routing handler's, beside its check of the Host header).
void bound_scope_server(httplib::Server& server);

}  // namespace hilnet
