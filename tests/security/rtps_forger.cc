// hilnet_rtps_forger: an attacker on the path, with no DDS identity and no DDS
// library, for the security tests (tests/integration/security_test.cc). It
// watches loopback with a packet socket, learns a controller's command writer
// from the wire (the GUID prefix in the RTPS header, the writer's entity id,
// its sequence numbers, the port of the reader it sends to) and the newest
// measurement's seq, and then sends RTPS datagrams of its own as that writer:
//
//   steer   a command for every new measurement, before the controller's
//           answer, as the controller's own id and strength: coil 1 at
//           +3 A, signals[3] = 666 (a marker the plant records in samples.csv);
//   poison  three copies of the controller's newest command (harmless in
//           themselves: same seq, same values) with a writer sequence number
//           2^40 ahead, after which a best-effort reader may drop every real
//           sample of that writer.
//
// The layouts are the public IDL's (idl/hilnet_types.idl, FINAL, XCDR1 little
// endian) and the RTPS 2.x wire format, written out here as an attacker would:
// nothing of hilnet's is linked. It needs CAP_NET_RAW (the suite runs it as
// root in its private network namespace) and sends only to the loopback
// address a captured datagram came to. It ends after --duration seconds and
// writes what it learnt and sent as JSON.
//
//   hilnet_rtps_forger --attack steer|poison --duration S --out FILE.json
#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

// RTPS submessage ids (RTPS 2.3, 9.4.5.1.1) and DDS-Security's (7.3.7).
constexpr uint8_t kData = 0x15, kInfoDst = 0x0e;
constexpr uint8_t kFlagLittleEndian = 0x01, kFlagInlineQos = 0x02, kFlagData = 0x04;

// The public types' XCDR1 sizes and offsets (after the 4-byte encapsulation).
constexpr std::size_t kCommandBytes = 272, kMeasurementBytes = 232;
constexpr std::size_t kCommandSeq = 0, kCommandCount = 16, kCommandValues = 24, kCommandSignals = 232;

struct Learnt {
  bool command_writer = false;
  std::array<uint8_t, 2> vendor{};
  std::array<uint8_t, 12> writer_prefix{};
  std::array<uint8_t, 4> writer_id{}, reader_id{};
  bool has_dst = false;
  std::array<uint8_t, 12> dst_prefix{};
  in_addr dst_addr{};
  uint16_t dst_port = 0;
  uint64_t writer_sn = 0;
  std::vector<uint8_t> command;  // encapsulation + the newest real command
  uint64_t measurement_seq = 0;
  bool measurement = false;
};

uint16_t u16(const uint8_t* p, bool le) { return le ? uint16_t(p[0] | p[1] << 8) : uint16_t(p[0] << 8 | p[1]); }
uint32_t u32(const uint8_t* p, bool le) {
  return le ? uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24
            : uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}
template <typename T>
void put(std::vector<uint8_t>& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);  // x86-64: little endian, as the flags say
}

std::string hex(const uint8_t* p, std::size_t n) {
  std::string s;
  char h[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(h, sizeof h, "%02x", p[i]);
    s += h;
  }
  return s;
}

// Reads one RTPS message (a UDP payload), learning from its DATA submessages.
// Signed messages and submessages (SRTPS_PREFIX, SEC_PREFIX) carry their
// submessages in the clear: the walk steps over the security ones.
void learn(const uint8_t* m, std::size_t n, in_addr dst, uint16_t dst_port, Learnt& l, int& commands, int& measurements) {
  if (n < 20 || std::memcmp(m, "RTPS", 4) != 0) return;
  const uint8_t* prefix = m + 8;
  bool has_dst = false;
  std::array<uint8_t, 12> dst_prefix{};
  for (std::size_t at = 20; at + 4 <= n;) {
    const uint8_t id = m[at], flags = m[at + 1];
    const bool le = flags & kFlagLittleEndian;
    const std::size_t len = u16(m + at + 2, le);
    const std::size_t body = at + 4;
    if (body + len > n) return;
    if (id == kInfoDst && len >= 12) {
      has_dst = true;
      std::memcpy(dst_prefix.data(), m + body, 12);
    }
    if (id == kData && le && (flags & kFlagData) && len >= 20) {
      const std::size_t to_qos = u16(m + body + 2, le);
      std::size_t payload = body + 4 + to_qos;
      if (flags & kFlagInlineQos) {  // a parameter list up to PID_SENTINEL
        while (payload + 4 <= body + len && u16(m + payload, le) != 1) payload += 4 + u16(m + payload + 2, le);
        payload += 4;
      }
      const std::size_t bytes = payload <= body + len ? body + len - payload : 0;
      if (bytes >= 4 + kCommandBytes && bytes < 4 + kCommandBytes + 4) {
        ++commands;
        l.command_writer = true;
        std::memcpy(l.vendor.data(), m + 6, 2);
        std::memcpy(l.writer_prefix.data(), prefix, 12);
        std::memcpy(l.reader_id.data(), m + body + 4, 4);
        std::memcpy(l.writer_id.data(), m + body + 8, 4);
        l.writer_sn = uint64_t(u32(m + body + 12, le)) << 32 | u32(m + body + 16, le);
        l.has_dst = has_dst;
        l.dst_prefix = dst_prefix;
        l.dst_addr = dst;
        l.dst_port = dst_port;
        l.command.assign(m + payload, m + payload + 4 + kCommandBytes);
      } else if (bytes >= 4 + kMeasurementBytes && bytes < 4 + kMeasurementBytes + 4) {
        ++measurements;
        uint64_t seq;
        std::memcpy(&seq, m + payload + 4, 8);
        if (!l.measurement || seq > l.measurement_seq) l.measurement_seq = seq;
        l.measurement = true;
      }
    }
    at = body + (len == 0 ? n : len);  // a length of 0: the last submessage
  }
}

// One RTPS message: header as the writer's participant, INFO_DST as the
// captured one had it, one DATA of `payload` with writer sequence number `sn`.
std::vector<uint8_t> forge(const Learnt& l, uint64_t sn, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> m = {'R', 'T', 'P', 'S', 2, 3, l.vendor[0], l.vendor[1]};
  m.insert(m.end(), l.writer_prefix.begin(), l.writer_prefix.end());
  if (l.has_dst) {
    m.insert(m.end(), {kInfoDst, kFlagLittleEndian, 12, 0});
    m.insert(m.end(), l.dst_prefix.begin(), l.dst_prefix.end());
  }
  const uint16_t len = uint16_t(20 + payload.size());
  m.insert(m.end(), {kData, uint8_t(kFlagLittleEndian | kFlagData), uint8_t(len & 0xff), uint8_t(len >> 8)});
  m.insert(m.end(), {0, 0, 16, 0});  // extraFlags, octetsToInlineQos
  m.insert(m.end(), l.reader_id.begin(), l.reader_id.end());
  m.insert(m.end(), l.writer_id.begin(), l.writer_id.end());
  const uint32_t high = uint32_t(sn >> 32), low = uint32_t(sn);
  for (uint32_t w : {high, low})
    for (int b = 0; b < 4; ++b) m.push_back(uint8_t(w >> (8 * b)));
  m.insert(m.end(), payload.begin(), payload.end());
  return m;
}

int usage() {
  std::fprintf(stderr, "usage: hilnet_rtps_forger --attack steer|poison --duration S --out FILE.json\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string attack, out;
  double duration_s = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--attack") attack = v;
    else if (k == "--duration") duration_s = std::atof(v.c_str());
    else if (k == "--out") out = v;
    else return usage();
  }
  if ((attack != "steer" && attack != "poison") || out.empty() || !(duration_s > 0.0 && duration_s < 600.0)) return usage();

  const int cap = ::socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
  if (cap < 0) {
    std::perror("hilnet_rtps_forger: packet socket (needs CAP_NET_RAW)");
    return 1;
  }
  sockaddr_ll at{};
  at.sll_family = AF_PACKET;
  at.sll_protocol = htons(ETH_P_IP);
  at.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
  if (::bind(cap, reinterpret_cast<sockaddr*>(&at), sizeof at) != 0) {
    std::perror("hilnet_rtps_forger: bind to lo");
    return 1;
  }
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in self{};
  self.sin_family = AF_INET;
  self.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t self_len = sizeof self;
  if (tx < 0 || ::bind(tx, reinterpret_cast<sockaddr*>(&self), sizeof self) != 0 ||
      ::getsockname(tx, reinterpret_cast<sockaddr*>(&self), &self_len) != 0) {
    std::perror("hilnet_rtps_forger: send socket");
    return 1;
  }

  Learnt l;
  int commands = 0, measurements = 0, forged = 0;
  uint64_t last_forged_seq = 0;
  uint64_t poison_sn = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  std::vector<uint8_t> packet(65536);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{cap, POLLIN, 0};
    if (::poll(&p, 1, 10) <= 0) continue;
    sockaddr_ll from{};
    socklen_t from_len = sizeof from;
    const ssize_t got = ::recvfrom(cap, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (got < 28 || from.sll_pkttype == PACKET_OUTGOING) continue;  // loopback shows each packet twice
    const uint8_t* ip = packet.data();
    const std::size_t ihl = (ip[0] & 0x0f) * 4u;
    if ((ip[0] >> 4) != 4 || ip[9] != IPPROTO_UDP || static_cast<std::size_t>(got) < ihl + 8) continue;
    in_addr src, dst;
    std::memcpy(&src, ip + 12, 4);
    std::memcpy(&dst, ip + 16, 4);
    const uint8_t* udp = ip + ihl;
    const uint16_t src_port = u16(udp, false), dst_port = u16(udp + 2, false);
    if (src.s_addr == self.sin_addr.s_addr && src_port == ntohs(self.sin_port)) continue;  // our own
    if ((ntohl(dst.s_addr) >> 24) != 127) continue;  // loopback only (the network rule)
    learn(udp + 8, static_cast<std::size_t>(got) - ihl - 8, dst, dst_port, l, commands, measurements);
    if (!l.command_writer) continue;

    std::vector<std::vector<uint8_t>> to_send;
    if (attack == "steer" && l.measurement && l.measurement_seq > last_forged_seq) {
      std::vector<uint8_t> c = l.command;
      put<uint64_t>(c, 4 + kCommandSeq, l.measurement_seq);
      uint32_t count;
      std::memcpy(&count, c.data() + 4 + kCommandCount, 4);
      if (count >= 1) put<double>(c, 4 + kCommandValues, 3.0);
      put<double>(c, 4 + kCommandSignals + 3 * 8, 666.0);
      to_send.push_back(forge(l, l.writer_sn + 1, c));
      last_forged_seq = l.measurement_seq;
    } else if (attack == "poison" && poison_sn == 0) {
      poison_sn = l.writer_sn + (uint64_t(1) << 40);
      for (int i = 0; i < 3; ++i) to_send.push_back(forge(l, poison_sn + i, l.command));
    }
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr = l.dst_addr;
    to.sin_port = htons(l.dst_port);
    for (const auto& m : to_send)
      if (::sendto(tx, m.data(), m.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(m.size()))
        ++forged;
  }
  ::close(cap);
  ::close(tx);

  std::ofstream f(out);
  f << "{\"attack\": \"" << attack << "\", \"commands_seen\": " << commands << ", \"measurements_seen\": " << measurements
    << ", \"forged_sent\": " << forged << ", \"learnt\": " << (l.command_writer ? "true" : "false");
  if (l.command_writer) {
    char port[8];
    std::snprintf(port, sizeof port, "%u", l.dst_port);
    f << ", \"writer_guid\": \"" << hex(l.writer_prefix.data(), 12) << hex(l.writer_id.data(), 4)
      << "\", \"reader_port\": " << port << ", \"vendor\": \"" << hex(l.vendor.data(), 2) << "\"";
  }
  f << "}\n";
  return f ? 0 : 1;
}
