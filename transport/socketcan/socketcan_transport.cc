#include "transport/socketcan/socketcan_transport.h"

#include "common/realtime_thread.h"
#include "transport/socketcan/can_bus_timing.h"
#include "transport/socketcan/can_frame_layout.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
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

// One CAN_RAW socket and the bus model in front of it. Frames this endpoint
// sends come back to it (CAN_RAW_RECV_OWN_MSGS) so that they take their
// place on the modelled bus, and are then dropped.
class CanLink {
 public:
  CanLink(const CanSettings& s) : s_(s) {
    if (s.base_id % 0x40 != 0 || s.base_id + 0x3F > 0x7FF) {
      throw std::runtime_error("can.base_id: must be a multiple of 0x40 below 0x7C0");
    }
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
    can_filter filter{s.base_id, 0x7C0u | CAN_EFF_FLAG | CAN_RTR_FLAG};
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      const std::string err = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("socketcan: bind " + s.interface + ": " + err);
    }
    // Kernel timestamps are CLOCK_REALTIME; the loops run on CLOCK_MONOTONIC.
    realtime_minus_monotonic_ns_ = realtime_ns() - monotonic_ns();
  }
  ~CanLink() { ::close(fd_); }
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  // Real-time safe.
  void send(const Frame& f) noexcept {
    canfd_frame out{};
    out.can_id = f.id;
    out.len = f.len;
    if (s_.fd) out.flags = CANFD_BRS;
    std::memcpy(out.data, f.data.data(), f.len);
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
  // waking for the socket and for the modelled bus's next delivery.
  bool wait(int64_t deadline_ns) noexcept {
    while (true) {
      const int64_t now = monotonic_ns();
      pump(now);
      if (ready_count_ > 0) return true;
      if (now >= deadline_ns) return false;
      const int64_t wait_ns = std::min(deadline_ns, bus_.next_event_ns()) - now;
      timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
      pollfd p{fd_, POLLIN, 0};
      ::ppoll(&p, 1, &ts, nullptr);
    }
  }

  BusStats stats() const {
    BusStats b = stats_;
    b.frames = bus_.frames();
    b.busy_s = static_cast<double>(bus_.busy_ns()) * 1e-9;
    b.observed_s = bus_.first_ns() >= 0 ? static_cast<double>(bus_.last_ns() - bus_.first_ns()) * 1e-9 : 0.0;
    b.load = b.observed_s > 0 ? b.busy_s / b.observed_s : 0.0;
    b.max_wait_s = static_cast<double>(bus_.max_wait_ns()) * 1e-9;
    const int64_t span = bus_.last_queued_ns() - bus_.first_ns();
    b.offered_load = span > 0 ? static_cast<double>(bus_.offered_ns()) / static_cast<double>(span) : 0.0;
    return b;
  }
  void count_corrupt() noexcept { ++stats_.corrupt_frames; }

 private:
  static constexpr int kReady = 64;

  int64_t duration_ns(const Frame& f) const noexcept {
    if (s_.fd) return static_cast<int64_t>(fd_frame_time_s(f.len, s_.bitrate_bps, s_.data_bitrate_bps) * 1e9);
    const int bits = s_.timing == BusTiming::kExact ? classic_frame_bits_exact(f.id, false, f.data.data(), f.len)
                                                    : classic_frame_bits_worst_case(f.len, false);
    return static_cast<int64_t>(bits / s_.bitrate_bps * 1e9);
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
    while (true) {
      canfd_frame in{};
      char control[CMSG_SPACE(sizeof(timespec))];
      iovec iov{&in, sizeof in};
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n <= 0) break;
      int64_t queued = monotonic_ns();
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          queued = static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec - realtime_minus_monotonic_ns_;
        }
      }
      Frame f;
      f.id = in.can_id & CAN_SFF_MASK;
      f.len = in.len;
      std::memcpy(f.data.data(), in.data, std::min<std::size_t>(in.len, 64));
      const bool own = (msg.msg_flags & MSG_CONFIRM) != 0;
      if (s_.timing == BusTiming::kNone) {
        if (!own) make_ready(f);
        continue;
      }
      const int slot = next_slot_;
      next_slot_ = (next_slot_ + 1) % BusModel::kCapacity;
      slots_[slot] = f;
      own_[slot] = own;
      if (!bus_.offer(queued, f.id, duration_ns(f), slot)) ++stats_.dropped_frames;
    }
    int slot = 0;
    int64_t delivered = 0;
    while (bus_.pop_delivered(now, slot, delivered)) {
      if (!own_[slot]) make_ready(slots_[slot]);
    }
  }

  CanSettings s_;
  int fd_ = -1;
  int64_t realtime_minus_monotonic_ns_ = 0;
  BusModel bus_;
  Frame slots_[BusModel::kCapacity];
  bool own_[BusModel::kCapacity] = {};
  int next_slot_ = 0;
  Frame ready_[kReady];
  int ready_head_ = 0, ready_count_ = 0;
  BusStats stats_;
};

class PlantSide final : public CanPlantEndpoint {
 public:
  PlantSide(const CanSettings& s, const PlantDescriptor& d)
      : link_(s), layout_(d, s.base_id, s.fd), period_s_(1.0 / d.sample_rate_hz) {}
  void set_reference_for_log(std::function<double(double)> reference) override { reference_ = std::move(reference); }

  void publish_descriptor(const PlantDescriptor&) override {
    Frame f;
    layout_.pack_descriptor(f);
    link_.send(f);
  }
  void publish_status(const PlantStatus&) override {}  // no status frame on the bus; the controller idles out
  // One controller on the bus: its hello frame is all there is to match.
  int wait_for_controllers(int, double timeout_s) override {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(timeout_s * 1e9);
    Frame f;
    while (monotonic_ns() < end) {
      publish_descriptor({});  // again, for a controller that started later
      const int64_t next = monotonic_ns() + 20'000'000;
      while (link_.wait(std::min(next, end))) {
        while (link_.receive(f)) {
          if (f.id == layout_.id(kHelloOffset)) {
            publish_descriptor({});  // the controller may have started after the last one
            return 1;
          }
        }
      }
    }
    return 0;
  }
  void publish_measurement(const Measurement& m) noexcept override {
    Frame f;
    layout_.pack_measurement(m, f);
    if (!(m.flags & kFlagWarmup)) newest_seq_ = m.seq;
    link_.send(f);
  }
  bool take_command(Command& c) noexcept override {
    Frame f;
    while (link_.receive(f)) {
      // A controller asking (again) for the descriptor gets it, also mid-run.
      if (f.id == layout_.id(kHelloOffset)) publish_descriptor({});
      if (f.id != layout_.id(kCommandOffset) && f.id != layout_.id(kWarmupCommandOffset)) continue;
      if (layout_.unpack_command(f, newest_seq_, c)) {
        if (reference_ && c.seq != kNoSeq) {
          c.reference_count = 1;
          c.reference[0] = reference_(static_cast<double>(c.seq) * period_s_);
        }
        return true;
      }
      link_.count_corrupt();
    }
    return false;
  }
  bool wait_command(int64_t deadline_ns) noexcept override { return link_.wait(deadline_ns); }
  BusStats bus_stats() const override { return link_.stats(); }

 private:
  CanLink link_;
  FrameLayout layout_;
  double period_s_;
  std::function<double(double)> reference_;
  uint64_t newest_seq_ = kNoSeq;
};

class ControllerSide final : public ControllerEndpoint {
 public:
  ControllerSide(const CanSettings& s, const PlantDescriptor& local, uint32_t id)
      : settings_(s), link_(s), layout_(local, s.base_id, s.fd), local_(local), id_(id) {
    last_values_.fill(0.0);
    for (std::size_t j = 0; j < local.commands.size() && j < kMaxChannels; ++j) last_values_[j] = local.commands[j].operating_value;
  }

  bool read_descriptor(PlantDescriptor& d, double timeout_s) override {
    const int64_t end = monotonic_ns() + static_cast<int64_t>(timeout_s * 1e9);
    Frame f, hello;
    layout_.pack_hello(hello);
    FrameLayout::DescriptorInfo info;
    while (monotonic_ns() < end) {
      link_.send(hello);
      const int64_t next = monotonic_ns() + 20'000'000;
      while (link_.wait(std::min(next, end))) {
        while (link_.receive(f)) {
          if (!FrameLayout::unpack_descriptor(f, settings_.base_id, info)) continue;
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
    if (c.seq != kNoSeq) {
      for (std::size_t j = 0; j < c.count && j < kMaxChannels; ++j) last_values_[j] = c.values[j];
      answered_ = true;
    }
  }
  bool take_measurement(Measurement& m) noexcept override {
    Frame f;
    bool got = false;
    while (link_.receive(f)) {
      if (f.id != layout_.id(kMeasurementOffset) && f.id != layout_.id(kWarmupMeasurementOffset)) continue;
      Measurement in;
      const uint64_t hint = newest_seq_ == kNoSeq ? kNoSeq : newest_seq_ + 1;
      if (!layout_.unpack_measurement(f, hint, in)) {
        link_.count_corrupt();
        continue;
      }
      if (!(in.flags & kFlagWarmup)) newest_seq_ = in.seq;
      // The plant samples at t_k = k T on its clock; the time is not on the wire.
      in.t_sample_ns = static_cast<int64_t>(std::llround(static_cast<double>(in.seq) * 1e9 / local_.sample_rate_hz));
      m = in;
      got = true;
    }
    if (got) {
      // One controller on the bus: what the plant applies is what it sent last.
      m.applied_count = static_cast<uint32_t>(local_.commands.size());
      m.applied = last_values_;
      m.applied_controller_id = answered_ ? id_ : 0;
    }
    return got;
  }
  bool wait_measurement(int64_t deadline_ns) noexcept override { return link_.wait(deadline_ns); }
  bool take_status(PlantStatus&) noexcept override { return false; }
  void publish_controller_status(const ControllerStatus&) override {}
  bool take_control_request(ControlRequest&) override { return false; }
  bool take_controller_status(ControllerStatus&) override { return false; }
  void set_ownership_strength(uint32_t) override {}

 private:
  CanSettings settings_;
  CanLink link_;
  FrameLayout layout_;
  PlantDescriptor local_;
  uint32_t id_;
  uint64_t newest_seq_ = kNoSeq;
  std::array<double, kMaxChannels> last_values_{};
  bool answered_ = false;
};

}  // namespace

std::unique_ptr<CanPlantEndpoint> make_plant_endpoint(const CanSettings& s, const PlantDescriptor& d) {
  return std::make_unique<PlantSide>(s, d);
}

std::unique_ptr<ControllerEndpoint> make_controller_endpoint(const CanSettings& s, const PlantDescriptor& local, uint32_t id) {
  return std::make_unique<ControllerSide>(s, local, id);
}

}  // namespace hilnet::can
