#include "deploy/cli/host_placement.h"

#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/dds_profile.h"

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
  // The process's own vendor's configuration: a Fast DDS profile, or a
  // Cyclone DDS domain configuration (initial peers only: parse_hosts).
  TransportKind vendor = s.transport;
  for (const auto& c : s.controllers) {
    if (c.name == process) vendor = c.transport;
  }
  const std::string file = out_dir + "/dds_" + process + ".xml";
  std::ofstream(file) << (vendor == TransportKind::kCycloneDds ? cyclonedds::host_config_xml(p.address, p.peers) : host_profile_xml(p));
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

void isolate_host(const Scenario& s, const std::string& process, const std::string& out_dir) {
  const std::string ns = s.hosts.at(process).netns;
  const std::string log = out_dir + "/isolate_" + process + ".log";
  if (run_program({"ip", "-n", ns, "-o", "link", "show"}, log, 10.0) != 0) {
    throw std::runtime_error("cannot list the links of netns '" + ns + "' (" + log + ")");
  }
  // Lines "2: eth0@if5: <...> ...": the name is the second field, before any '@'.
  // Every one of them goes down, or the cut fails: a partition that left a
  // link up would be recorded as one.
  std::vector<std::string> links;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const auto end = line.find_first_of(":@", colon + 2);
    const std::string link = line.substr(colon + 2, end == std::string::npos ? std::string::npos : end - colon - 2);
    if (link != "lo") links.push_back(link);  // an argument of its own: no name can do harm
  }
  for (const auto& link : links) {
    if (run_program({"ip", "-n", ns, "link", "set", "dev", link, "down"}, log, 10.0) != 0) {
      throw std::runtime_error("cannot take link " + link + " of netns '" + ns + "' down (" + log + ")");
    }
  }
}

}  // namespace hilnet
