// hilnet scope: a running loop in the browser. A DDS participant that reads
// the plant's telemetry, descriptor and the controllers' statuses (the
// monitor role under security; the operator role adds steering), and a local
// web server for the page: / the page, /api/state a JSON snapshot,
// /api/stream server-sent events at 25 Hz, POST /api/control a request to a
// controller (with the token the scope prints). Not real-time safe; it never
// reads the periodic topics.
#pragma once

#include "run/scenario.h"

#include <atomic>
#include <string>

namespace hilnet {

struct ScopeOptions {
  std::string plant = "bearing";      // the plant's instance name
  int domain = 0;
  std::string address = "127.0.0.1";  // where the page is served: this machine only unless asked
  int port = 8080;
  TransportKind transport = TransportKind::kFastDds;
  std::string security_dir;           // a secured run's security directory
  std::string identity = "operator";  // an operator steers; a monitor only watches
  double lead_s = 0.05;               // activate: from the plant's newest sample to the hand-over
  // What the page must send to steer (it reads it from its address,
  // ?token=...), and the file only this user can read that holds it: the
  // token itself is never printed nor logged. Both empty: a fresh token, in
  // a file of a fresh private directory, removed at the end.
  std::string token;
  std::string token_file;
};

// 128 random bits in hex, from /dev/urandom: what a page must send to steer.
std::string new_scope_token();

// A fresh token written to `path`, a new file only this user can read (it
// must not exist: O_EXCL, no link followed); returns the token. Throws
// std::runtime_error naming the file.
std::string write_new_scope_token(const std::string& path);

// How a page gets to steer, said where the address is printed.
std::string how_to_steer(const std::string& url, const std::string& token_file);

// "[ADDR:]PORT" -> address and port; throws std::invalid_argument naming the value.
void parse_listen_address(const std::string& text, ScopeOptions& o);

// Serves until `stop` is set; returns the process exit code.
int run_scope(const ScopeOptions& o, const std::atomic<bool>& stop);

}  // namespace hilnet
