#include "transport/socketcan/socketcan_transport.h"

#include "common/realtime_thread.h"
#include "transport/socketcan/can_bus_timing.h"
#include "transport/socketcan/can_faults.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <initializer_list>
#include <ctime>
#include <stdexcept>

namespace hilnet::can {

bool socketcan_available(std::string* why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (why != nullptr) *why = std::string("socket(AF_CAN) fails: ") + std::strerror(errno) + " (this kernel has no SocketCAN)";
    return false;
  }
  ::close(fd);
  return true;
}

namespace {

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Kernel receive timestamps are CLOCK_REALTIME; the loops run on
// CLOCK_MONOTONIC. The offset from the tightest of a few bracketed reads: a
// preemption between two reads (hundreds of microseconds in a VM under
// software emulation) would shift every frame's time on the modelled bus.
int64_t realtime_minus_monotonic_ns() {
  int64_t best_span = INT64_MAX, offset = 0;
  for (int i = 0; i < 32; ++i) {
    const int64_t before = monotonic_ns(), real = realtime_ns(), after = monotonic_ns();
    if (after - before < best_span) {
      best_span = after - before;
      offset = real - (before + (after - before) / 2);
    }
  }
  return offset;
}

uint32_t kinds(std::initializer_list<FrameKind> list) {
  uint32_t bits = 0;
  for (const FrameKind k : list) bits |= 1u << static_cast<int>(k);
  return bits;
}

// Which of the plant's IDs a socket hears: all of them (a loop's socket, whose
// bus model must see every frame), only management frames and heartbeats
// (a controller's second socket, for its agent thread), or those and the
// plant's status (an operator's).
enum class Hears { kAll, kManagement, kOperator };

// One CAN_RAW socket, the bus model in front of it and the faults in front
// of its sends. Frames this endpoint sends come back to it
// (CAN_RAW_RECV_OWN_MSGS) so that they take their place on the modelled
// bus, and are then dropped. While the node is bus-off (*bus_off) it sends
// nothing and what arrives is read and discarded.
class CanLink {
 public:
  // `wakes_for`: the kinds of frame a wait() returns for on time (bits of FrameKind).
  CanLink(const CanSettings& s, Hears hears, uint32_t node, uint32_t stream, const std::atomic<bool>* bus_off, uint32_t wakes_for)
      : s_(s), faults_(s.faults, node, stream), bus_off_(bus_off) {
    for (uint32_t offset = 0; offset < 0x40; ++offset) {
      if ((wakes_for >> static_cast<int>(classify(s.base_id + offset, s.base_id).kind)) & 1u) wanted_ |= uint64_t{1} << offset;
    }
    if (hears != Hears::kAll) s_.timing = BusTiming::kNone;  // management traffic models no bus
    fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) throw std::runtime_error(std::string("socketcan: socket(AF_CAN): ") + std::strerror(errno));
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, s.interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
      const std::string err = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("socketcan: no interface '" + s.interface + "': " + err);
    }
    const int on = 1;
    if (s.fd && ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      ::close(fd_);
      throw std::runtime_error("socketcan: " + s.interface + " does not take CAN FD frames");
    }
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on);
    ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
    ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    const uint32_t strict = CAN_EFF_FLAG | CAN_RTR_FLAG;
    if (hears == Hears::kAll) {
      can_filter filter{s.base_id, 0x7C0u | strict};
      ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter);
    } else {
      can_filter filters[3] = {{s.base_id + kNmtOffset, 0x7FFu | strict}, {s.base_id + kHeartbeatOffset, 0x7F8u | strict},
                               {s.base_id + kPlantStatusOffset, 0x7FFu | strict}};
      ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters, (hears == Hears::kOperator ? 3 : 2) * sizeof(can_filter));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      const std::string err = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("socketcan: bind " + s.interface + ": " + err);
    }
    realtime_minus_monotonic_ns_ = realtime_minus_monotonic_ns();
  }
  ~CanLink() { ::close(fd_); }
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  // Real-time safe.
  void send(const Frame& f) noexcept {
    if (off()) {
      ++stats_.bus_off_unsent;
      return;
    }
    canfd_frame out{};
    out.can_id = f.id;
    out.len = f.len;
    if (s_.fd) out.flags = CANFD_BRS;
    std::memcpy(out.data, f.data.data(), f.len);
    switch (faults_.next()) {
      case FrameFate::kDropped:
        ++stats_.injected_drops;
        return;
      case FrameFate::kCorrupted: {
        const int bit = faults_.bit(f.len);
        out.data[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
        ++stats_.injected_corruptions;
        break;
      }
      case FrameFate::kDelivered: break;
    }
    const std::size_t size = s_.fd ? CANFD_MTU : CAN_MTU;
    if (::write(fd_, &out, size) != static_cast<ssize_t>(size)) ++stats_.dropped_frames;
  }

  // Real-time safe: the next frame the bus has delivered, if any.
  bool receive(Frame& f) noexcept {
    pump(monotonic_ns());
    if (ready_count_ == 0) return false;
    f = ready_[ready_head_];
    ready_head_ = (ready_head_ + 1) % kReady;
    --ready_count_;
    return true;
  }

  // Real-time safe: blocks until a frame is ready or the deadline passes,
  // waking for the socket and for the modelled bus's next delivery. A timed
  // wake comes late (tens of microseconds on a host, hundreds in a VM under
  // software emulation), which would add to every frame the model holds
  // back: the link learns by how much and asks to be woken that much before
  // a delivery, then spins to it.
  bool wait(int64_t deadline_ns) noexcept {
    bool spinning = false;
    while (true) {
      const int64_t now = monotonic_ns();
      pump(now);
      if (ready_count_ > 0) return true;
      if (now >= deadline_ns) return false;
      // Only the frames this receiver waits for are worth a spin; the others
      // are delivered by the next pump, whenever it comes.
      const int64_t delivery = bus_.next_wanted_delivery_ns([this](uint32_t id) { return wanted(id); });
      if (delivery <= deadline_ns && delivery - now <= wake_lag_ns_) {
        if (!spinning) ++stats_.spun_deliveries;
        spinning = true;
        continue;  // spin to it
      }
      spinning = false;
      const int64_t wake = delivery <= deadline_ns ? delivery - wake_lag_ns_ : deadline_ns;
      const int64_t wait_ns = wake - now;
      timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
      pollfd p{fd_, POLLIN, 0};
      if (::ppoll(&p, 1, &ts, nullptr) == 0 && delivery <= deadline_ns) {
        const int64_t late = monotonic_ns() - wake;
        ++stats_.timed_wakes;
        wake_lag_ns_ = std::clamp<int64_t>((7 * wake_lag_ns_ + late) / 8, 0, kMaxWakeLagNs);
      }
    }
  }

  BusStats stats() const {
    BusStats b = stats_;
    b.frames = bus_.frames();
    b.dropped_frames += bus_.dropped();
    b.busy_s = static_cast<double>(bus_.busy_ns()) * 1e-9;
    b.observed_s = bus_.first_ns() >= 0 ? static_cast<double>(bus_.last_ns() - bus_.first_ns()) * 1e-9 : 0.0;
    b.load = b.observed_s > 0 ? b.busy_s / b.observed_s : 0.0;
    b.max_wait_s = static_cast<double>(bus_.max_wait_ns()) * 1e-9;
    const int64_t span = bus_.last_queued_ns() - bus_.first_ns();
    b.offered_load = span > 0 ? static_cast<double>(bus_.offered_ns()) / static_cast<double>(span) : 0.0;
    b.timed_wake_lag_s = static_cast<double>(wake_lag_ns_) * 1e-9;
    return b;
  }
  void count_corrupt() noexcept { ++stats_.corrupt_frames; }
  void count_foreign() noexcept { ++stats_.foreign_frames; }
  void count_bus_off_episode() noexcept { ++stats_.bus_off_episodes; }

 private:
  static constexpr int kReady = 64;
  // More than the modelled bus can hold between two pumps (its queue and
  // the frame on it), few enough that a pump stays short.
  static constexpr int kReadsPerPump = BusModel::kSlots;
  static constexpr int64_t kMaxWakeLagNs = 1'000'000;  // never spin longer than this for one frame

  bool off() const noexcept { return bus_off_ != nullptr && bus_off_->load(std::memory_order_relaxed); }
  bool wanted(uint32_t id) const noexcept { return id >= s_.base_id && id <= s_.base_id + 0x3F && ((wanted_ >> (id - s_.base_id)) & 1u); }

  int64_t duration_ns(const Frame& f) const noexcept {
    if (s_.fd) return std::llround(fd_frame_time_s(f.len, s_.bitrate_bps, s_.data_bitrate_bps) * 1e9);
    const int bits = s_.timing == BusTiming::kExact ? classic_frame_bits_exact(f.id, false, f.data.data(), f.len)
                                                    : classic_frame_bits_worst_case(f.len, false);
    return std::llround(bits / s_.bitrate_bps * 1e9);  // 95 bit at 1 Mbit/s is 95000 ns, not 94999
  }

  void make_ready(const Frame& f) noexcept {
    if (ready_count_ == kReady) {
      ++stats_.dropped_frames;
      return;
    }
    ready_[(ready_head_ + ready_count_) % kReady] = f;
    ++ready_count_;
  }

  // Reads what the socket has, offers it to the bus model, releases what the bus delivered.
  void pump(int64_t now) noexcept {
    // At most kReadsPerPump frames a call: a node flooding faster than any
    // bus could carry (vcan has no bit rate) must not hold the loop in
    // here. What it leaves waits in the socket, whose overflow the kernel
    // counts (SO_RXQ_OVFL).
    for (int reads = 0; reads < kReadsPerPump; ++reads) {
      canfd_frame in{};
      char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
      iovec iov{&in, sizeof in};
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n <= 0) break;
      const bool own = (msg.msg_flags & MSG_CONFIRM) != 0;
      if (off()) {
        if (!own) ++stats_.bus_off_unheard;
        continue;
      }
      int64_t queued = monotonic_ns();
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          queued = static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec - realtime_minus_monotonic_ns_;
        } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t overflowed = 0;  // the socket's count since it was opened
          std::memcpy(&overflowed, CMSG_DATA(c), sizeof overflowed);
          stats_.socket_overflows = overflowed;
        }
      }
      Frame f;
      f.id = in.can_id & CAN_SFF_MASK;
      f.len = std::min<uint8_t>(in.len, 64);
      std::memcpy(f.data.data(), in.data, f.len);
      if (s_.timing == BusTiming::kNone) {
        if (!own) make_ready(f);
        continue;
      }
      const int slot = bus_.offer(queued, f.id, duration_ns(f));
      if (slot < 0) continue;
      slots_[slot] = f;
      own_[slot] = own;
    }
    int slot = 0;
    int64_t delivered = 0;
    while (bus_.pop_delivered(now, slot, delivered)) {
      if (!own_[slot]) make_ready(slots_[slot]);
    }
  }

  CanSettings s_;
  FaultDraw faults_;
  const std::atomic<bool>* bus_off_;
  int fd_ = -1;
  int64_t realtime_minus_monotonic_ns_ = 0;
  BusModel bus_;
  Frame slots_[BusModel::kSlots];  // the data of the frames the model holds, by its slot
  bool own_[BusModel::kSlots] = {};
  Frame ready_[kReady];
  int ready_head_ = 0, ready_count_ = 0;
  int64_t wake_lag_ns_ = 0;  // how late a timed wait returns (learnt)
  uint64_t wanted_ = 0;      // bit n: the frame at base + n is one wait() spins for

  BusStats stats_;
};

// A node's fault windows (CanFaults::bus_off or heartbeat_loss), entered at
// the first sample at or after a window's start that the node sees, left
// duration_s later on its own clock. Real-time safe after construction.
class FaultSchedule {
 public:
  FaultSchedule(const std::vector<NodeWindow>& windows, uint32_t node, double sample_rate_hz) {
    for (const auto& w : windows) {
      if (w.node == node && count_ < kMax) {
        windows_[count_++] = {static_cast<uint64_t>(std::llround(w.at_s * sample_rate_hz)), static_cast<int64_t>(w.duration_s * 1e9)};
      }
    }
  }
  // At sample seq (kNoSeq: no sample seen): whether the node has just entered a window.
  bool enter(uint64_t seq, int64_t now_ns) noexcept {
    if (off.load(std::memory_order_relaxed) || next_ >= count_ || seq == kNoSeq || seq < windows_[next_].from_seq) return false;
    until_ns_ = now_ns + windows_[next_].duration_ns;
    ++next_;
    off.store(true, std::memory_order_relaxed);
    return true;
  }
  void update(int64_t now_ns) noexcept {
    if (off.load(std::memory_order_relaxed) && now_ns >= until_ns_) off.store(false, std::memory_order_relaxed);
  }
  std::atomic<bool> off{false};

 private:
  static constexpr int kMax = 16;
  struct Window {
    uint64_t from_seq;
    int64_t duration_ns;
  };
  std::array<Window, kMax> windows_{};
  int count_ = 0, next_ = 0;
  int64_t until_ns_ = 0;
};

constexpr double kPlantStatusPeriodS = 0.1;  // the plant's status frame when nothing changes

class PlantSide final : public CanPlantEndpoint {
 public:
  PlantSide(const CanSettings& s, const PlantDescriptor& d, NodeSet nodes)
      : nodes_set_(nodes),
        bus_off_(s.faults.bus_off, 0, d.sample_rate_hz),
        link_(s, Hears::kAll, 0, 0, &bus_off_.off, kinds({FrameKind::kCommand, FrameKind::kWarmupAnswer, FrameKind::kHello})),
        layout_(d, s.base_id, s.fd),
        period_s_(1.0 / d.sample_rate_hz),
        status_period_samples_(std::max<uint64_t>(1, static_cast<uint64_t>(kPlantStatusPeriodS * d.sample_rate_hz))),
        heartbeat_timeout_ns_(static_cast<int64_t>(s.heartbeat_timeout_s * 1e9)) {
    layout_.set_check_command_crc(s.check_command_crc);
  }
  void set_reference_for_log(std::function<double(double)> reference) override { reference_ = std::move(reference); }

  void publish_descriptor(const PlantDescriptor&) override {
    Frame f;
    layout_.pack_descriptor(f);
    link_.send(f);
    last_descriptor_ns_ = monotonic_ns();
  }
  void publish_status(const PlantStatus&) override {}  // the plant's end is not on the bus; the controllers idle out
  // Every node that says hello counts once.
  int wait_for_controllers(int expected, double timeout_s) override {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(timeout_s * 1e9);
    Frame f;
    while (monotonic_ns() < end) {
      publish_descriptor({});  // again, for a controller that started later
      const int64_t next = monotonic_ns() + 20'000'000;
      while (link_.wait(std::min(next, end))) {
        while (link_.receive(f)) {
          const FrameId which = layout_.classify(f.id);
          if (which.kind != FrameKind::kHello || !crc_ok(f) || !configured(which.node) || said_hello_[which.node]) continue;
          said_hello_[which.node] = true;
          publish_descriptor({});  // the controller may have started after the last one
          if (++hellos_ >= expected) return hellos_;
        }
      }
    }
    return hellos_;
  }
  void publish_measurement(const Measurement& m) noexcept override {
    const int64_t now = monotonic_ns();
    bus_off_.update(now);
    if (!(m.flags & kFlagWarmup)) {
      newest_seq_ = m.seq;
      if (bus_off_.enter(m.seq, now)) link_.count_bus_off_episode();
      // Whose commands the plant applies: before the measurement that first
      // shows it, so that every node knows it when it steps on that sample.
      // A change goes out on kStatusRepeats samples in a row: one lost or
      // corrupted frame would otherwise hide it for a status period.
      if (m.applied_controller_id != announced_node_) status_repeats_left_ = kStatusRepeats;
      if (status_repeats_left_ > 0 || m.seq >= next_status_seq_) {
        Frame status;
        layout_.pack_plant_status({m.applied_controller_id <= kMaxNodes ? m.applied_controller_id : 0,
                                   static_cast<uint8_t>(m.flags & 0xFF), static_cast<uint8_t>(m.seq & 0xFF)},
                                  status);
        link_.send(status);
        announced_node_ = m.applied_controller_id;
        next_status_seq_ = m.seq + status_period_samples_;
        if (status_repeats_left_ > 0) --status_repeats_left_;
      }
    }
    Frame f;
    layout_.pack_measurement(m, f);
    link_.send(f);
  }
  bool take_command(Command& c) noexcept override {
    Frame f;
    while (link_.receive(f)) {
      const FrameId which = layout_.classify(f.id);
      if (which.kind == FrameKind::kOther || (which.node != 0 && !configured(which.node))) {
        link_.count_foreign();  // an ID no one uses, or a node the run does not have: nothing it sends counts
        continue;
      }
      if (!layout_.intact(f)) {
        link_.count_corrupt();
        continue;
      }
      switch (which.kind) {
        case FrameKind::kHello:
          // A controller asking (again) for the descriptor gets it, also
          // mid-run, but at most every 20 ms: a flood of hellos (the lowest
          // priority) must not become a flood of descriptors (almost the highest).
          if (monotonic_ns() - last_descriptor_ns_ >= kDescriptorIntervalNs) publish_descriptor({});
          // A node starting (again): its consumer starts at its first heartbeat.
          consumer_armed_[which.node] = false;
          continue;
        case FrameKind::kHeartbeat: {
          if (!layout_.heartbeat_valid(f)) {
            link_.count_corrupt();  // the right ID with the wrong length or role
            continue;
          }
          NodeStats& n = nodes_[which.node];
          const int64_t now = monotonic_ns();
          if (n.heartbeats > 0) n.max_heartbeat_gap_s = std::max(n.max_heartbeat_gap_s, static_cast<double>(now - last_heartbeat_ns_[which.node]) * 1e-9);
          last_heartbeat_ns_[which.node] = now;
          ++n.heartbeats;
          consumer_armed_[which.node] = true;
          taken_for_failed_[which.node] = false;  // beating again
          continue;
        }
        case FrameKind::kCommand:
          if (heartbeat_lost(which.node)) {
            ++nodes_[which.node].commands_without_heartbeat;
            continue;
          }
          break;
        case FrameKind::kWarmupAnswer: break;
        default: continue;
      }
      if (!layout_.unpack_command(f, newest_seq_, c)) {
        link_.count_corrupt();  // the right ID with the wrong length
        continue;
      }
      if (which.kind == FrameKind::kCommand) ++nodes_[which.node].commands;
      if (reference_ && c.seq != kNoSeq) {
        c.reference_count = 1;
        c.reference[0] = reference_(static_cast<double>(c.seq) * period_s_);
      }
      return true;
    }
    return false;
  }
  bool wait_command(int64_t deadline_ns) noexcept override { return link_.wait(deadline_ns); }
  BusStats bus_stats() const override { return link_.stats(); }
  std::array<NodeStats, kMaxNodes + 1> node_stats() const override { return nodes_; }

 private:
  static constexpr int kStatusRepeats = 3;
  static constexpr int64_t kDescriptorIntervalNs = 20'000'000;
  bool configured(uint32_t node) const noexcept { return node <= kMaxNodes && ((nodes_set_ >> node) & 1u); }
  // The heartbeat consumer: whether a node that has beaten has been silent
  // longer than the timeout (its first such command counts a loss). Off
  // with a timeout of 0.
  bool heartbeat_lost(uint32_t node) noexcept {
    NodeStats& n = nodes_[node];
    if (heartbeat_timeout_ns_ <= 0 || !consumer_armed_[node] || monotonic_ns() - last_heartbeat_ns_[node] <= heartbeat_timeout_ns_) {
      return false;
    }
    if (!taken_for_failed_[node]) ++n.heartbeat_losses;
    taken_for_failed_[node] = true;
    return true;
  }

  NodeSet nodes_set_;
  FaultSchedule bus_off_;
  CanLink link_;
  FrameLayout layout_;
  double period_s_;
  uint64_t status_period_samples_;
  int status_repeats_left_ = 0;
  int64_t last_descriptor_ns_ = 0;
  std::function<double(double)> reference_;
  uint64_t newest_seq_ = kNoSeq;
  std::array<bool, kMaxNodes + 1> said_hello_{};
  int hellos_ = 0;
  uint32_t announced_node_ = 0;
  uint64_t next_status_seq_ = 0;
  std::array<NodeStats, kMaxNodes + 1> nodes_{};
  std::array<int64_t, kMaxNodes + 1> last_heartbeat_ns_{};
  std::array<bool, kMaxNodes + 1> consumer_armed_{};  // from the node's first heartbeat (since its last hello)
  std::array<bool, kMaxNodes + 1> taken_for_failed_{};
  int64_t heartbeat_timeout_ns_;
};

// The request a management frame carries, as the controllers' agents take it.
// The bus carries no request ids: each node numbers the frames it took (after
// the scenario's own ids, which count from 1). Nodes that heard the same
// frames agree; one that was off the bus or dropped a flood's excess does not,
// and the ids only name requests in each controller's own report.
ControlRequest request_of(const NmtRequest& n, uint64_t number, uint32_t own_node, const std::string& own_name) {
  ControlRequest r;
  r.id = 1'000'000 + number;
  r.action = n.action;
  r.target = n.node == own_node ? own_name : node_name(n.node);
  r.previous = n.previous;
  r.args = n.cold ? kActivateCold : "";
  r.at_seq = n.at_seq;
  return r;
}

class ControllerSide final : public CanControllerEndpoint {
 public:
  ControllerSide(const CanSettings& s, const PlantDescriptor& local, uint32_t id, std::string name)
      : settings_(s),
        bus_off_(s.faults.bus_off, id, local.sample_rate_hz),
        heartbeat_loss_(s.faults.heartbeat_loss, id, local.sample_rate_hz),
        link_(s, Hears::kAll, id, 0, &bus_off_.off,
              kinds({FrameKind::kMeasurement, FrameKind::kWarmupMeasurement, FrameKind::kDescriptor})),
        management_(s, Hears::kManagement, id, 1, &bus_off_.off, 0),
        layout_(local, s.base_id, s.fd),
        local_(local),
        id_(id),
        name_(std::move(name)) {
    if (id < 1 || id > kMaxNodes) {
      throw std::runtime_error("socketcan: controller id " + std::to_string(id) + " is not a node of the bus (1.." + std::to_string(kMaxNodes) + ")");
    }
    heard_seq_.fill(kNoSeq);
    for (auto& v : heard_) {
      v.fill(0.0);
      for (std::size_t j = 0; j < local.commands.size() && j < kMaxChannels; ++j) v[j] = local.commands[j].operating_value;
    }
  }

  bool read_descriptor(PlantDescriptor& d, double timeout_s) override {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(timeout_s * 1e9);
    Frame f, hello;
    layout_.pack_hello(id_, hello);
    FrameLayout::DescriptorInfo info;
    while (monotonic_ns() < end) {
      link_.send(hello);
      const int64_t next = monotonic_ns() + 20'000'000;
      while (link_.wait(std::min(next, end))) {
        while (link_.receive(f)) {
          if (!FrameLayout::unpack_descriptor(f, settings_.base_id, info)) continue;
          if (info.version != kLayoutVersion) {
            throw std::invalid_argument("the plant on " + settings_.interface + " speaks CAN layout " + std::to_string(info.version) +
                                        ", this controller layout " + std::to_string(kLayoutVersion));
          }
          if (info.measurements != local_.measurements.size() || info.commands != local_.commands.size()) {
            throw std::invalid_argument("controller does not fit the plant: the plant on " + settings_.interface + " has " +
                                        std::to_string(info.measurements) + " measurement and " + std::to_string(info.commands) +
                                        " command channels, this configuration " + std::to_string(local_.measurements.size()) +
                                        " and " + std::to_string(local_.commands.size()));
          }
          d = local_;
          d.plant = plant_kind_name(info.kind);
          d.sample_rate_hz = info.rate_hz;
          link_.send(hello);  // the plant may have missed the first
          return true;
        }
      }
    }
    return false;
  }

  void publish_command(const Command& c) noexcept override {
    Frame f;
    Command out = c;
    out.controller_id = id_;
    layout_.pack_command(out, f);
    link_.send(f);
    if (c.seq != kNoSeq) note_command(id_, c);
  }
  bool take_measurement(Measurement& m) noexcept override {
    const int64_t now = monotonic_ns();
    bus_off_.update(now);
    Frame f;
    bool got = false;
    while (link_.receive(f)) {
      if (!crc_ok(f)) {
        link_.count_corrupt();
        continue;
      }
      const FrameId which = layout_.classify(f.id);
      if (which.kind == FrameKind::kPlantStatus) {
        PlantStatusFrame p;
        if (layout_.unpack_plant_status(f, p)) applied_node_ = p.applied_node;
        continue;
      }
      if (which.kind == FrameKind::kCommand && which.node != id_) {
        // Another node's command: what the plant applies if that node owns it.
        Command other;
        if (layout_.unpack_command(f, seq_hint(now), other)) note_command(which.node, other);
        continue;
      }
      if (which.kind != FrameKind::kMeasurement && which.kind != FrameKind::kWarmupMeasurement) continue;
      Measurement in;
      if (!layout_.unpack_measurement(f, seq_hint(now), in)) {
        link_.count_corrupt();
        continue;
      }
      if (!(in.flags & kFlagWarmup)) {
        newest_seq_ = in.seq;
        newest_seq_ns_ = now;
        heartbeat_loss_.update(now);
        heartbeat_loss_.enter(in.seq, now);
        if (bus_off_.enter(in.seq, now)) {
          link_.count_bus_off_episode();
          return false;  // gone from the bus before this sample reached the law
        }
      }
      // The plant samples at t_k = k T on its clock; the time is not on the wire.
      in.t_sample_ns = static_cast<int64_t>(std::llround(static_cast<double>(in.seq) * 1e9 / local_.sample_rate_hz));
      m = in;
      got = true;
    }
    if (got) {
      // What the plant applies, as the bus tells it: its status frame names
      // the node, that node's last command frame holds the values.
      m.applied_count = static_cast<uint32_t>(local_.commands.size());
      m.applied_controller_id = applied_node_;
      m.applied = heard_[applied_node_];
      m.applied_seq = applied_node_ == 0 ? kNoSeq : heard_seq_[applied_node_];
    }
    return got;
  }
  bool wait_measurement(int64_t deadline_ns) noexcept override { return link_.wait(deadline_ns); }
  bool take_status(PlantStatus&) noexcept override { return false; }
  // The agent thread's: heartbeats and management frames come on a socket of its own.
  void publish_controller_status(const ControllerStatus& s) override {
    if (heartbeat_loss_.off.load(std::memory_order_relaxed)) {
      heartbeats_withheld_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    Frame f;
    layout_.pack_heartbeat(id_, s.role, s.strength, f);
    management_.send(f);
  }
  bool take_control_request(ControlRequest& r) override {
    drain_management();
    if (requests_.empty()) return false;
    r = request_of(requests_.front(), ++nmt_count_, id_, name_);
    requests_.pop_front();
    return true;
  }
  bool take_controller_status(ControllerStatus& s) override {
    drain_management();
    if (statuses_.empty()) return false;
    s = statuses_.front();
    statuses_.pop_front();
    return true;
  }
  void set_ownership_strength(uint32_t) override {}  // each command frame carries it
  BusStats bus_stats() const override {
    BusStats b = link_.stats();
    const BusStats m = management_.stats();
    b.corrupt_frames += m.corrupt_frames;
    b.injected_drops += m.injected_drops;
    b.injected_corruptions += m.injected_corruptions;
    b.bus_off_unsent += m.bus_off_unsent;
    b.bus_off_unheard += m.bus_off_unheard;
    b.requests_refused = requests_dropped_;
    b.heartbeats_withheld = heartbeats_withheld_.load(std::memory_order_relaxed);
    return b;
  }

 private:
  // The sample number a frame arriving now most likely carries: the newest
  // known plus the samples the clock says have passed since it, so that a
  // gap of more than 128 samples (bus-off, a burst of losses) does not shift
  // the restored number by a multiple of 256.
  uint64_t seq_hint(int64_t now) const noexcept {
    if (newest_seq_ == kNoSeq) return kNoSeq;
    const double passed = static_cast<double>(now - newest_seq_ns_) * 1e-9 * local_.sample_rate_hz;
    return newest_seq_ + std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(std::max(passed, 0.0))));
  }

  void note_command(uint32_t node, const Command& c) noexcept {
    for (std::size_t j = 0; j < c.count && j < kMaxChannels; ++j) heard_[node][j] = c.values[j];
    heard_seq_[node] = c.seq;
  }
  // Heartbeats and management frames, sorted; a frame with a bad CRC is counted and dropped.
  void drain_management() {
    constexpr std::size_t kKept = 64;  // a flood of frames cannot grow these without bound
    Frame f;
    while (management_.receive(f)) {
      if (!crc_ok(f)) {
        management_.count_corrupt();
        continue;
      }
      ControllerStatus s;
      NmtRequest n;
      if (layout_.unpack_heartbeat(f, s)) {
        if (s.controller_id != id_ && statuses_.size() < kKept) statuses_.push_back(s);
      } else if (layout_.unpack_nmt(f, n)) {
        // At most one request per 10 ms: a flood of management frames must
        // not grow the agent's records without bound.
        const int64_t now = monotonic_ns();
        if (requests_.size() < kKept && now - last_request_ns_ >= kRequestIntervalNs) {
          requests_.push_back(n);
          last_request_ns_ = now;
        } else {
          ++requests_dropped_;
        }
      }
    }
  }

  CanSettings settings_;
  FaultSchedule bus_off_;
  FaultSchedule heartbeat_loss_;  // kept by the loop thread; the agent reads its `off`
  std::atomic<uint64_t> heartbeats_withheld_{0};
  CanLink link_, management_;
  FrameLayout layout_;
  PlantDescriptor local_;
  uint32_t id_;
  std::string name_;
  uint64_t newest_seq_ = kNoSeq;
  int64_t newest_seq_ns_ = 0;  // when newest_seq_ arrived
  uint32_t applied_node_ = 0;
  std::array<std::array<double, kMaxChannels>, kMaxNodes + 1> heard_{};
  std::array<uint64_t, kMaxNodes + 1> heard_seq_{};
  uint64_t nmt_count_ = 0;
  std::deque<ControllerStatus> statuses_;
  std::deque<NmtRequest> requests_;
  static constexpr int64_t kRequestIntervalNs = 10'000'000;
  int64_t last_request_ns_ = 0;
  uint64_t requests_dropped_ = 0;
};

class OperatorSide final : public CanOperatorEndpoint {
 public:
  OperatorSide(const CanSettings& s, const PlantDescriptor& d, const std::array<std::string, kMaxNodes + 1>& names)
      : link_(s, Hears::kOperator, 0, 2, nullptr, 0), layout_(d, s.base_id, s.fd), names_(names) {
    for (uint32_t n = 1; n <= kMaxNodes; ++n) {
      if (names_[n].empty()) names_[n] = node_name(n);
    }
  }
  // A parameter set has no frame (its text does not fit one); the rest go at once (at_seq 0).
  bool publish_request(const ControlRequest& r, int, double) override {
    if (r.action == ControlRequest::Action::kSet) return false;
    const auto at = std::find(names_.begin() + 1, names_.end(), r.target);
    if (at == names_.end()) return false;
    NmtRequest n;
    n.action = r.action;
    n.node = static_cast<uint32_t>(at - names_.begin());
    n.previous = r.previous;
    n.cold = r.args == kActivateCold;
    n.at_seq = r.at_seq > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(r.at_seq);
    Frame f;
    layout_.pack_nmt(n, f);
    link_.send(f);
    return true;
  }
  bool take_controller_status(ControllerStatus& s) override {
    Frame f;
    while (link_.receive(f)) {
      PlantStatusFrame p;
      if (layout_.unpack_plant_status(f, p)) {
        applied_ = p.applied_node;
        heard_applied_ = true;
      }
      if (!layout_.unpack_heartbeat(f, s)) continue;
      s.name = names_[s.controller_id];
      return true;
    }
    return false;
  }
  bool applied_node(uint32_t& node) override {  // as of the last take_controller_status
    node = applied_;
    return heard_applied_;
  }
  bool take_telemetry(Telemetry&) override { return false; }  // a bus has no room for it
  bool take_descriptor(PlantDescriptor&) override { return false; }

 private:
  CanLink link_;
  FrameLayout layout_;
  std::array<std::string, kMaxNodes + 1> names_;
  uint32_t applied_ = 0;
  bool heard_applied_ = false;
};

}  // namespace

std::unique_ptr<CanPlantEndpoint> make_plant_endpoint(const CanSettings& s, const PlantDescriptor& d, NodeSet nodes) {
  return std::make_unique<PlantSide>(s, d, nodes);
}

std::unique_ptr<CanOperatorEndpoint> make_operator_endpoint(const CanSettings& s, const PlantDescriptor& d,
                                                            const std::array<std::string, kMaxNodes + 1>& names) {
  return std::make_unique<OperatorSide>(s, d, names);
}

std::unique_ptr<CanControllerEndpoint> make_controller_endpoint(const CanSettings& s, const PlantDescriptor& local, uint32_t id,
                                                                const std::string& name) {
  return std::make_unique<ControllerSide>(s, local, id, name);
}

}  // namespace hilnet::can
