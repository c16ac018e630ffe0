#include "deploy/cli/can_tools.h"

#include "common/config_node.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/stepper_plant.h"
#include "transport/socketcan/can_bus_timing.h"
#include "transport/socketcan/can_frame_layout.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace hilnet {

namespace {

struct Signal {
  std::string name, unit;
  int start = 0, length = 0;
  bool is_signed = false;
  double factor = 1, offset = 0;
};

struct Message {
  uint32_t id = 0;
  std::string name;
  int dlc = 0;
  std::vector<Signal> signals;
};

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

// One plant's messages: management, descriptor, the plant's status,
// measurement (and warm-up), and per controller node its command (and
// warm-up answer), heartbeat and hello.
void add_plant(std::ostringstream& o, const PlantDescriptor& d, uint32_t base, const std::string& prefix) {
  const can::FrameLayout layout(d, base, false);
  auto sg = [&](const std::string& name, int start, int len, bool sgn, double factor, const std::string& unit, double lo,
                double hi, const std::string& rx) {
    o << " SG_ " << name << " : " << start << "|" << len << "@1" << (sgn ? "-" : "+") << " (" << num(factor) << ",0) ["
      << num(lo) << "|" << num(hi) << "] \"" << unit << "\" " << rx << "\n";
  };
  auto bo = [&](uint32_t offset, const std::string& name, int bytes, const std::string& tx) {
    o << "\nBO_ " << base + offset << " " << prefix << "_" << name << ": " << bytes << " " << tx << "\n";
  };
  std::string all_nodes;
  for (uint32_t n = 1; n <= can::kMaxNodes; ++n) all_nodes += (n > 1 ? "," : "") + can::node_name(n);
  bo(can::kNmtOffset, "management", 8, "operator");
  sg("action", 0, 8, false, 1, "", 0, 3, all_nodes);
  sg("node", 8, 8, false, 1, "", 1, can::kMaxNodes, all_nodes);
  sg("previous_role", 16, 4, false, 1, "", 0, 3, all_nodes);
  sg("cold", 20, 1, false, 1, "", 0, 1, all_nodes);
  sg("at_seq", 24, 32, false, 1, "", 0, 4294967295.0, all_nodes);
  sg("crc", 56, 8, false, 1, "", 0, 255, all_nodes);
  bo(can::kDescriptorOffset, "descriptor", 8, "plant");
  sg("plant_kind", 0, 8, false, 1, "", 0, 255, all_nodes);
  sg("measurement_channels", 8, 8, false, 1, "", 0, 255, all_nodes);
  sg("command_channels", 16, 8, false, 1, "", 0, 255, all_nodes);
  sg("sample_rate", 24, 16, false, 1, "Hz", 0, 65535, all_nodes);
  sg("layout_version", 40, 8, false, 1, "", 0, 255, all_nodes);
  sg("crc", 56, 8, false, 1, "", 0, 255, all_nodes);
  bo(can::kPlantStatusOffset, "plant_status", 4, "plant");
  sg("applied_node", 0, 8, false, 1, "", 0, can::kMaxNodes, all_nodes);
  sg("flags", 8, 8, false, 1, "", 0, 255, all_nodes);
  sg("seq", 16, 8, false, 1, "", 0, 255, all_nodes);
  sg("crc", 24, 8, false, 1, "", 0, 255, all_nodes);
  // The channels as signals from start_bit on, then the CRC byte.
  auto channels = [&](const std::vector<ChannelDescriptor>& list, int bit, const std::string& rx) {
    for (const auto& c : list) {
      const int width = 8 * can::wire_bytes(c);
      sg(c.name, bit, width, true, can::wire_quantum(c), c.unit, c.min_value, c.max_value, rx);
      bit += width;
    }
    sg("crc", bit, 8, false, 1, "", 0, 255, rx);
  };
  for (const auto offset : {can::kMeasurementOffset, can::kWarmupMeasurementOffset}) {
    bo(offset, offset == can::kWarmupMeasurementOffset ? "warmup_measurement" : "measurement", layout.measurement_bytes(), "plant");
    sg("seq", 0, 8, false, 1, "", 0, 255, all_nodes);
    channels(d.measurements, 8, all_nodes);
  }
  for (uint32_t n = 1; n <= can::kMaxNodes; ++n) {
    const std::string node = can::node_name(n);
    for (const auto offset : {can::kCommandOffset, can::kWarmupAnswerOffset}) {
      bo(offset + n, (offset == can::kWarmupAnswerOffset ? "warmup_answer_" : "command_") + node, layout.command_bytes(), node);
      sg("seq", 0, 8, false, 1, "", 0, 255, "plant");
      sg("strength", 8, 8, false, 1, "", 0, 255, "plant");
      channels(d.commands, 16, "plant");
    }
    bo(can::kHeartbeatOffset + n, "heartbeat_" + node, 3, node);
    sg("role", 0, 8, false, 1, "", 0, 3, "plant");
    sg("strength", 8, 8, false, 1, "", 0, 255, "plant");
    sg("crc", 16, 8, false, 1, "", 0, 255, "plant");
    bo(can::kHelloOffset + n, "hello_" + node, 1, node);
    sg("crc", 0, 8, false, 1, "", 0, 255, "plant");
  }
  o << "\n";
}

std::map<uint32_t, Message> read_dbc(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the DBC file");
  std::map<uint32_t, Message> out;
  Message* current = nullptr;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "BO_") {
      Message m;
      std::string name;
      ls >> m.id >> name >> m.dlc;
      if (!name.empty() && name.back() == ':') name.pop_back();
      m.name = name;
      current = &(out[m.id] = m);
    } else if (tag == "SG_" && current != nullptr) {
      Signal s;
      char sign = '+', order = '1';
      const int got = std::sscanf(line.c_str(), " SG_ %*s : %d|%d@%c%c (%lf,%lf)", &s.start, &s.length, &order, &sign, &s.factor, &s.offset);
      if (got != 6 || order != '1') throw ConfigError(path + ":" + std::to_string(n) + ": cannot read the signal (little-endian @1 only)");
      std::istringstream ns(line);
      std::string skip;
      ns >> skip >> s.name;
      s.is_signed = sign == '-';
      current->signals.push_back(s);
    }
  }
  return out;
}

double decode(const Signal& s, const uint8_t* data) {
  uint64_t raw = 0;
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;
    raw |= static_cast<uint64_t>((data[bit / 8] >> (bit % 8)) & 1u) << i;
  }
  double v = static_cast<double>(raw);
  if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) & 1u) v -= std::ldexp(1.0, s.length);
  return v * s.factor + s.offset;
}

}  // namespace

std::string make_dbc() {
  std::ostringstream o;
  o << "VERSION \"hilnet can layout " << static_cast<int>(can::kLayoutVersion) << "\"\n\n"
    << "NS_ :\n\nBS_:\n\nBU_: plant operator";
  for (uint32_t n = 1; n <= can::kMaxNodes; ++n) o << " " << can::node_name(n);
  o << "\n";
  add_plant(o, BearingPlant(BearingParams{}).descriptor("bearing", 5000.0), 0x100, "bearing");
  add_plant(o, StepperPlant(StepperParams{}).descriptor("stepper", 2000.0), 0x140, "stepper");
  o << "CM_ \"hilnet's frames (transport/socketcan/can_frame_layout.h). crc: CRC-8/SAE-J1850 over the 11-bit ID "
       "(2 bytes, little endian) and the bytes before it. seq: the sample number mod 256. node N is the controller with id N; "
       "role: 0 shadow, 1 standby, 2 active, 3 exiting; management action: 0 activate, 1 standby, 2 shadow, 3 exit "
       "(at_seq 0: at once). Generated by hilnet can-dbc.\";\n";
  return o.str();
}

nlohmann::json analyse_can_log(const CanLogOptions& o) {
  const std::map<uint32_t, Message> dbc = read_dbc(o.dbc_path);
  std::ifstream in(o.log_path);
  if (!in) throw ConfigError(o.log_path + ": cannot read the candump log");
  std::ofstream csv;
  if (!o.csv_path.empty()) {
    csv.open(o.csv_path);
    csv << "t_s,id,message,crc_ok,signals\n";
  }
  nlohmann::json messages = nlohmann::json::object(), per_second = nlohmann::json::array();
  uint64_t frames = 0, unknown = 0, crc_errors = 0;
  double bits = 0.0, t_first = -1.0, t_last = 0.0;
  double second_start = -1.0, second_bits = 0.0;
  uint64_t second_frames = 0;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    // (1797205254.051103) vcan0 102#3B
    double t = 0.0;
    char iface[32], frame_text[300];
    if (std::sscanf(line.c_str(), "(%lf) %31s %299s", &t, iface, frame_text) != 3) continue;
    const std::string ft(frame_text);
    const auto hash = ft.find('#');
    if (hash == std::string::npos) continue;
    const uint32_t id = static_cast<uint32_t>(std::stoul(ft.substr(0, hash), nullptr, 16));
    std::string hex = ft.substr(hash + 1);
    if (!hex.empty() && hex[0] == '#') hex = hex.substr(2);  // CAN FD: ##<flags>
    uint8_t data[64] = {};
    const int len = static_cast<int>(std::min<std::size_t>(hex.size() / 2, 64));
    for (int i = 0; i < len; ++i) data[i] = static_cast<uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    ++frames;
    if (t_first < 0) t_first = t;
    t_last = t;
    const int frame_bits = o.exact ? can::classic_frame_bits_exact(id, false, data, len) : can::classic_frame_bits_worst_case(len, false);
    bits += frame_bits;
    if (second_start < 0) second_start = t;
    if (t >= second_start + 1.0) {
      per_second.push_back({{"t_s", second_start - t_first}, {"frames", second_frames}, {"bits", second_bits},
                            {"load", second_bits / o.bitrate_bps}});
      second_start += std::floor((t - second_start) / 1.0) * 1.0;
      second_bits = 0.0;
      second_frames = 0;
    }
    second_bits += frame_bits;
    ++second_frames;
    const auto it = dbc.find(id);
    if (it == dbc.end()) {
      ++unknown;
      continue;
    }
    const Message& m = it->second;
    const bool crc_ok = len > 0 && can::crc8(id, data, len - 1) == data[len - 1] && len == m.dlc;
    if (!crc_ok) ++crc_errors;
    messages[m.name] = messages.value(m.name, 0) + 1;
    if (csv.is_open()) {
      char ts[32];
      std::snprintf(ts, sizeof ts, "%.6f", t);
      csv << ts << "," << id << "," << m.name << "," << (crc_ok ? 1 : 0) << ",";
      for (std::size_t i = 0; i < m.signals.size(); ++i) csv << (i ? ";" : "") << m.signals[i].name << "=" << num(decode(m.signals[i], data));
      csv << "\n";
    }
  }
  const double span = t_last - t_first;
  return {{"frames", frames}, {"messages", messages}, {"unknown_ids", unknown}, {"crc_errors", crc_errors}, {"bits", bits},
          {"span_s", span}, {"load", span > 0 ? bits / (o.bitrate_bps * span) : 0.0}, {"per_second", per_second},
          {"bit_stuffing", o.exact ? "exact" : "worst case"}};
}

}  // namespace hilnet
