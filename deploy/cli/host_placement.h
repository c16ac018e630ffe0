// Plant and controllers on separate hosts (scenario hosts:): each process is
// started in its host's network namespace with a DDS profile bound to that
// host's address, and the Discovery Server runs on the plant's host.
#pragma once

#include "deploy/cli/process_runner.h"
#include "run/scenario.h"

#include <memory>
#include <string>
#include <vector>

namespace hilnet {

// The command line that starts `process` ("plant" or a controller's name) on
// its host: argv itself without hosts:, else prefixed with `ip netns exec` and
// given the host's DDS profile, written to out_dir/dds_<process>.xml.
std::vector<std::string> on_host(const Scenario& s, const std::string& process, std::vector<std::string> argv,
                                 const std::string& out_dir);

// fast-discovery-server on the plant's host, supervised like the others
// (dds.discovery: discovery_server); nullptr when the scenario has none.
std::unique_ptr<ChildProcess> start_discovery_server(const Scenario& s, const std::string& out_dir);

// A network partition of the process's host: every link but loopback goes
// down. Throws with the reason when ip refuses.
void isolate_host(const Scenario& s, const std::string& process, const std::string& out_dir);

}  // namespace hilnet
