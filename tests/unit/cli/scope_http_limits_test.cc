// The scope's HTTP rules that decide before a body is read
// (deploy/cli/scope_http_limits.h); the server itself under attack is
// tests/scope/scope_test.py.
#include "deploy/cli/scope_http_limits.h"

#include <gtest/gtest.h>

#include <atomic>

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

}  // namespace
}  // namespace hilnet
