#include "deploy/cli/host_placement.h"

#include "deploy/cli/dds_profile.h"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace hilnet {

namespace {
std::vector<std::string> in_netns(const std::string& netns, std::vector<std::string> argv) {
  if (netns.empty()) return argv;
  // ip netns exec execs the command: the child's pid stays the process's own.
  std::vector<std::string> full{"/usr/bin/env", "ip", "netns", "exec", netns};
  full.insert(full.end(), argv.begin(), argv.end());
  return full;
}
}  // namespace

std::vector<std::string> on_host(const Scenario& s, const std::string& process, std::vector<std::string> argv,
                                 const std::string& out_dir) {
  if (s.hosts.empty()) return argv;
  const HostPlacement& host = s.hosts.at(process);
  HostProfile p;
  p.discovery = s.discovery;
  p.address = host.address;
  p.server_address = s.hosts.at("plant").address;
  p.server_port = s.discovery_server_port;
  for (const auto& [name, other] : s.hosts) {
    if (other.address != host.address) p.peers.push_back(other.address);
  }
  const std::string file = out_dir + "/dds_" + process + ".xml";
  std::ofstream(file) << host_profile_xml(p);
  argv.insert(argv.end(), {"--dds-profile", file, "--dds-profile-name", kHostProfileName});
  return in_netns(host.netns, argv);
}

std::unique_ptr<ChildProcess> start_discovery_server(const Scenario& s, const std::string& out_dir) {
  if (s.discovery != "discovery_server") return nullptr;
  const HostPlacement& host = s.hosts.at("plant");
  // Server id 0 (the GUID prefix the clients' profiles name), UDPv4 on the
  // plant host's address only.
  const std::string file = out_dir + "/dds_discovery_server.xml";
  std::ofstream(file) << discovery_server_profile_xml(host.address, s.discovery_server_port);
  return std::make_unique<ChildProcess>("discovery_server",
                                        in_netns(host.netns, {"/usr/bin/fast-discovery-server", "-x", file}),
                                        out_dir + "/discovery_server.log");
}

void isolate_host(const Scenario& s, const std::string& process) {
  const std::string ns = s.hosts.at(process).netns;
  const std::string cmd = "for l in $(ip -n '" + ns + "' -o link show | awk -F': ' '{print $2}' | cut -d@ -f1); do "
                          "[ \"$l\" = lo ] || ip -n '" + ns + "' link set dev \"$l\" down || exit 1; done";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot take the links of netns '" + ns + "' down");
}

}  // namespace hilnet
