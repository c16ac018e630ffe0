#include "transport/fastdds/dds_profile.h"

#include <arpa/inet.h>

#include <sstream>
#include <stdexcept>

namespace hilnet {

void check_ipv4(const std::string& what, const std::string& a) {
  in_addr parsed{};
  if (inet_pton(AF_INET, a.c_str(), &parsed) != 1) throw std::invalid_argument(what + ": '" + a + "' is not an IPv4 address");
}

namespace {
std::string locator(const std::string& address, int port = 0) {
  std::ostringstream os;
  os << "<locator><udpv4><address>" << address << "</address>";
  if (port > 0) os << "<port>" << port << "</port>";
  os << "</udpv4></locator>";
  return os.str();
}
}  // namespace

namespace {
constexpr const char* kServerPrefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";  // fast-discovery-server -i 0

std::string udp_transport(const std::string& address) {
  return "    <transport_descriptors>\n      <transport_descriptor>\n"
         "        <transport_id>hilnet_udp_host</transport_id>\n        <type>UDPv4</type>\n"
         "        <interfaceWhiteList><address>" + address + "</address></interfaceWhiteList>\n"
         "      </transport_descriptor>\n    </transport_descriptors>\n";
}
const char* kUdpOnly =
    "        <useBuiltinTransports>false</useBuiltinTransports>\n"
    "        <userTransports><transport_id>hilnet_udp_host</transport_id></userTransports>\n";
}  // namespace

std::string discovery_server_profile_xml(const std::string& address, int port) {
  check_ipv4("server address", address);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    << "<!-- hilnet Discovery Server at " << address << ":" << port << ", UDPv4 on that address only. -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n  <profiles>\n" << udp_transport(address)
    << "    <participant profile_name=\"hilnet_discovery_server\" is_default_profile=\"true\">\n      <rtps>\n"
    << "        <prefix>" << kServerPrefix << "</prefix>\n" << kUdpOnly << "        <builtin>\n"
    << "          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>\n"
    << "          <metatrafficUnicastLocatorList>" << locator(address, port) << "</metatrafficUnicastLocatorList>\n"
    << "        </builtin>\n      </rtps>\n    </participant>\n  </profiles>\n</dds>\n";
  return x.str();
}

std::string host_profile_xml(const HostProfile& p) {
  check_ipv4("address", p.address);
  const bool server = p.discovery == "discovery_server";
  if (!server && p.discovery != "initial_peers") {
    throw std::invalid_argument("discovery: '" + p.discovery + "' is not discovery_server or initial_peers");
  }
  if (server) check_ipv4("server address", p.server_address);
  if (server && (p.server_port < 1 || p.server_port > 65535)) throw std::invalid_argument("server port out of range");
  if (!server && p.peers.empty()) throw std::invalid_argument("initial_peers: no peer addresses");
  for (const auto& peer : p.peers) check_ipv4("peer", peer);

  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    << "<!-- hilnet participant profile for the host at " << p.address << ": UDPv4 on that address only,\n"
    << "     no shared memory, no multicast; discovery "
    << (server ? "through the Discovery Server at " + p.server_address + ":" + std::to_string(p.server_port)
               : std::string("by unicast to the listed initial peers"))
    << ". -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n  <profiles>\n" << udp_transport(p.address)
    << "    <participant profile_name=\"" << kHostProfileName << "\" is_default_profile=\"true\">\n      <rtps>\n"
    << kUdpOnly << "        <defaultUnicastLocatorList>" << locator(p.address) << "</defaultUnicastLocatorList>\n"
    << "        <builtin>\n";
  if (server) {
    x << "          <discovery_config>\n            <discoveryProtocol>CLIENT</discoveryProtocol>\n"
      << "            <discoveryServersList>\n              <RemoteServer prefix=\"" << kServerPrefix << "\">\n"
      << "                <metatrafficUnicastLocatorList>" << locator(p.server_address, p.server_port)
      << "</metatrafficUnicastLocatorList>\n              </RemoteServer>\n            </discoveryServersList>\n"
      << "          </discovery_config>\n";
  }
  x << "          <metatrafficUnicastLocatorList>" << locator(p.address) << "</metatrafficUnicastLocatorList>\n";
  if (!server) {
    x << "          <initialPeersList>";
    for (const auto& peer : p.peers) x << locator(peer);
    x << "</initialPeersList>\n";
  }
  x << "        </builtin>\n      </rtps>\n    </participant>\n  </profiles>\n</dds>\n";
  return x.str();
}

}  // namespace hilnet
