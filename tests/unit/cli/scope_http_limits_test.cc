// The scope's HTTP rules that decide before a body is read
// (deploy/cli/scope_http_limits.h); the server itself under attack is
// tests/scope/scope_test.py.
#include "deploy/cli/scope_http_limits.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

namespace hilnet {
namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

httplib::Request request(const std::string& method, const std::string& path, httplib::Headers headers) {
  httplib::Request r;
  r.method = method;
  r.path = path;
  r.headers = std::move(headers);
  return r;
}

TEST(ScopeHttpLimits, TheTokenMatchesOnlyWhole) {
  EXPECT_TRUE(same_token(kToken, kToken));
  EXPECT_FALSE(same_token(kToken.substr(0, 31), kToken));
  EXPECT_FALSE(same_token(kToken + "0", kToken));
  EXPECT_FALSE(same_token("", kToken));
  EXPECT_FALSE(same_token("", ""));  // a scope without a token steers for nobody
  std::string last = kToken;
  last.back() = 'e';
  EXPECT_FALSE(same_token(last, kToken));
}

// Only a body with a Content-Length of at most 4 KiB is ever read (the
// route then refuses an untokened one: the scope test); every other body is
// refused from the headers.
TEST(ScopeHttpLimits, OnlyABodyWithASmallLengthIsEverRead) {
  EXPECT_FALSE(refuse_body(request("POST", "/api/control", {{"Content-Length", "120"}, {"X-Hilnet-Token", kToken}})));
  EXPECT_FALSE(refuse_body(request("POST", "/api/control", {{"Content-Length", "120"}})));  // read, then 403 from the route
  EXPECT_FALSE(refuse_body(request("GET", "/api/state", {})));                              // no body
  // A POST without a length: httplib would read it until the peer closes.
  for (const char* method : {"POST", "PUT", "PATCH", "PRI"}) {
    auto endless = refuse_body(request(method, "/api/control", {{"X-Hilnet-Token", kToken}}));
    ASSERT_TRUE(endless) << method;
    EXPECT_EQ(endless->status, 411) << method;
  }
  // Chunked: refused whatever else it carries, before a chunk is read.
  auto chunked = refuse_body(request("POST", "/api/control", {{"Transfer-Encoding", "chunked"}, {"X-Hilnet-Token", kToken}}));
  ASSERT_TRUE(chunked);
  EXPECT_EQ(chunked->status, 411);
  auto big = refuse_body(request("POST", "/api/control", {{"Content-Length", "4097"}, {"X-Hilnet-Token", kToken}}));
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  for (const char* length : {"99999999999999999999", "-1", "1e3", "", "+12"}) {
    auto odd = refuse_body(request("POST", "/api/control", {{"Content-Length", length}, {"X-Hilnet-Token", kToken}}));
    ASSERT_TRUE(odd) << length;
    EXPECT_EQ(odd->status, 413) << length;
  }
}

TEST(ScopeHttpLimits, TheTokenHolderKeepsStreamsTheOthersCannotTake) {
  StreamSlots slots;
  int anyone = 0;
  for (int i = 0; i < 10; ++i) anyone += slots.take(false);
  EXPECT_EQ(anyone, kStreamsForAnyone);
  EXPECT_TRUE(slots.take(true));
  EXPECT_TRUE(slots.take(true));
  EXPECT_FALSE(slots.take(true));
  slots.give_back(false);
  EXPECT_TRUE(slots.take(false));
}

TEST(ScopeHttpLimits, TheQueueRunsEveryJobOnItsWorkersAndStops) {
  std::atomic<int> ran{0};
  {
    BoundedTaskQueue q(2, 4);
    for (int i = 0; i < 50; ++i) q.enqueue([&] { ran.fetch_add(1); });  // waits while 4 are queued
    q.shutdown();
  }
  EXPECT_EQ(ran.load(), 50);
}

// What an untokened client gets for a chunked POST of 8 MiB over a real
// socket, and how much of it reached the route. It sends the headers, waits
// up to 2 s for an answer given from them alone, then sends the body and
// reads the answer.
struct ChunkedPost {
  std::string status_line;
  std::size_t body_bytes_at_route = 0;
};

ChunkedPost post_8_mib_chunked(httplib::Server& server) {
  std::atomic<std::size_t> at_route{0};
  server.Post("/api/control", [&](const httplib::Request& req, httplib::Response& res) {
    at_route = req.body.size();
    res.set_content("taken\n", "text/plain");
  });
  const int port = server.bind_to_any_port("127.0.0.1");
  std::thread listener([&] { server.listen_after_bind(); });
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ChunkedPost out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    const timeval wait{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    const std::string head = "POST /api/control HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\nTransfer-Encoding: chunked\r\n\r\n";
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    char answer[512] = {};
    ssize_t got = ::recv(fd, answer, sizeof answer - 1, 0);
    if (got <= 0) {
      const std::string chunk = "10000\r\n" + std::string(0x10000, 'x') + "\r\n";
      for (int i = 0; i < 128; ++i) ::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL);
      ::send(fd, "0\r\n\r\n", 5, MSG_NOSIGNAL);
      const timeval longer{10, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &longer, sizeof longer);
      got = ::recv(fd, answer, sizeof answer - 1, 0);
    }
    if (got > 0) out.status_line = std::string(answer, static_cast<std::size_t>(got)).substr(0, std::string(answer).find("\r\n"));
  }
  ::close(fd);
  server.stop();
  listener.join();
  out.body_bytes_at_route = at_route;
  return out;
}

// The scope's bounds and body check answer 411 from the headers, and no
// byte reaches the route. The counterpart, httplib as the scope used it
// before (no bounds, no check): all 8 MiB are read and handed over.
TEST(ScopeHttpLimits, AChunkedBodyIsRefusedFromItsHeadersWhereABareServerReadsItAll) {
  httplib::Server bounded;
  bound_scope_server(bounded);
  bounded.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    return answered_refusal(req, res) ? httplib::Server::HandlerResponse::Handled : httplib::Server::HandlerResponse::Unhandled;
  });
  const ChunkedPost refused = post_8_mib_chunked(bounded);
  EXPECT_EQ(refused.status_line, "HTTP/1.1 411 Length Required");
  EXPECT_EQ(refused.body_bytes_at_route, 0u);

  httplib::Server bare;
  const ChunkedPost read = post_8_mib_chunked(bare);
  EXPECT_EQ(read.status_line, "HTTP/1.1 200 OK");
  EXPECT_EQ(read.body_bytes_at_route, std::size_t{8} << 20);
}

}  // namespace
}  // namespace hilnet
