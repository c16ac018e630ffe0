// Fast DDS participant profiles for plant and controllers on separate hosts:
// UDPv4 bound to the host's own address only (no shared memory, no multicast),
// discovery through a Discovery Server or a fixed list of initial peers.
// `hilnet dds-profile` writes one per host; `hilnet run` writes one per process
// when a scenario places its processes on hosts (hosts:).
#pragma once

#include <string>
#include <vector>

namespace hilnet {

constexpr const char* kHostProfileName = "hilnet_host";
constexpr int kDiscoveryServerPort = 11811;

struct HostProfile {
  std::string discovery = "discovery_server";  // discovery_server | initial_peers
  std::string address;                         // this host's IPv4 address: the only one used
  std::string server_address;                  // discovery_server: where the server listens
  int server_port = kDiscoveryServerPort;
  std::vector<std::string> peers;              // initial_peers: the other hosts' addresses
};

// Throws std::invalid_argument naming the bad field.
std::string host_profile_xml(const HostProfile& p);
// The Discovery Server's own profile (fast-discovery-server -x FILE): server
// id 0, UDPv4 on the given address only. Without it the server also offers
// shared memory, and on one machine the clients, which have none, never
// match through it.
std::string discovery_server_profile_xml(const std::string& address, int port);
// Throws std::invalid_argument unless a is a dotted IPv4 address.
void check_ipv4(const std::string& what, const std::string& a);

}  // namespace hilnet
