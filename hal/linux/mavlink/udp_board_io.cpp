#include "hal/linux/mavlink/udp_board_io.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

namespace pampc {
namespace mavlink {

namespace {
bool parseAddress(const char* text, std::uint16_t port, sockaddr_in& out) {
  std::memset(&out, 0, sizeof out);
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  return text != nullptr && inet_pton(AF_INET, text, &out.sin_addr) == 1;
}
}  // namespace

template <typename S>
UdpBoardIo<S>::~UdpBoardIo() {
  close();
}

template <typename S>
Status UdpBoardIo<S>::open(const UdpLinkParams<S>& params) {
  close();
  if (!params.thrust_map.isValid() || !(params.estimate_timeout_s > 0.0) ||
      !(params.command_timeout_s > 0.0) || !(params.heartbeat_period_s > 0.0) ||
      params.max_datagrams_per_poll <= 0 || params.receive_buffer_bytes < 0) {
    return Status::kInvalidArgument;
  }
  filter_address_ = params.accept_address != nullptr;
  if (filter_address_ && !parseAddress(params.accept_address, 0, accept_from_)) {
    return Status::kInvalidArgument;
  }
  sockaddr_in local{};
  if (!parseAddress(params.bind_address, params.bind_port, local)) return Status::kInvalidArgument;
  fixed_remote_ = params.remote_address != nullptr;
  have_remote_ = false;
  if (fixed_remote_) {
    if (!parseAddress(params.remote_address, params.remote_port, remote_)) return Status::kInvalidArgument;
    have_remote_ = true;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    last_errno_ = errno;
    return Status::kInvalidArgument;
  }
  if (params.receive_buffer_bytes > 0) {
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &params.receive_buffer_bytes,
                       sizeof params.receive_buffer_bytes);
  }
  socklen_t opt_len = sizeof receive_buffer_bytes_;
  if (::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes_, &opt_len) != 0) {
    receive_buffer_bytes_ = 0;
  }
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    last_errno_ = errno;
    ::close(fd);
    return Status::kInvalidArgument;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) == 0) bound_port_ = ntohs(bound.sin_port);
  fd_ = fd;
  params_ = params;
  encoder_ = Encoder(params.sysid, params.compid);
  parser_.reset();
  estimate_ = StateEstimate<S>{};
  poi_ = PoiMeasurement<S>{};
  estimate_rx_s_ = valid_estimate_rx_s_ = poi_rx_s_ = -1.0;
  last_heartbeat_s_ = -1e300;
  counters_ = UdpLinkCounters{};
  return Status::kOk;
}

template <typename S>
void UdpBoardIo<S>::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

template <typename S>
void UdpBoardIo<S>::poll() {
  if (fd_ < 0) return;
  std::uint8_t datagram[2048];
  for (int i = 0; i < params_.max_datagrams_per_poll; ++i) {
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, datagram, sizeof datagram, 0,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) last_errno_ = errno;
      return;
    }
    ++counters_.datagrams_in;
    if (filter_address_ && from.sin_addr.s_addr != accept_from_.sin_addr.s_addr) {
      ++counters_.datagrams_wrong_address;
      continue;
    }
    // A datagram holds whole frames: a frame cut short at its end is dropped here, never
    // completed with the bytes of the next datagram (which may come from another sender).
    parser_.reset();
    parser_.parse(datagram, static_cast<std::size_t>(n),
                  [&](const Frame& frame) { handleFrame(frame, from); });
  }
}

template <typename S>
void UdpBoardIo<S>::handleFrame(const Frame& frame, const sockaddr_in& from) {
  if (!params_.accept_any_system && frame.sysid != params_.target_system) {
    ++counters_.frames_wrong_system;
    return;
  }
  const bool from_flight_controller = frame.compid == params_.target_component;
  if (!fixed_remote_ && from_flight_controller) {  // answer the flight controller, no one else
    remote_ = from;
    have_remote_ = true;
  }
  const double now_s = clock_.now_s();
  Odometry odo;
  PampcPoi poi;
  const bool is_odometry = frame.msgid == MessageTraits<Odometry>::def.id;
  const bool is_poi = frame.msgid == MessageTraits<PampcPoi>::def.id;
  if ((is_odometry && params_.estimate_compid != 0 && frame.compid != params_.estimate_compid) ||
      (is_poi && params_.poi_compid != 0 && frame.compid != params_.poi_compid)) {
    ++counters_.frames_wrong_component;
    return;
  }
  if (decode(frame, odo)) {
    StateEstimate<S> est;
    if (odometryToEstimate(odo, static_cast<S>(now_s), est) == Status::kOk) {
      estimate_ = est;
      estimate_rx_s_ = now_s;
      if (est.valid) valid_estimate_rx_s_ = now_s;
      ++counters_.odometry_in;
    } else {
      ++counters_.odometry_rejected;
    }
  } else if (decode(frame, poi)) {
    PoiMeasurement<S> m;
    if (poiToMeasurement(poi, static_cast<S>(now_s), m) == Status::kOk) {
      poi_ = m;
      poi_rx_s_ = now_s;
      ++counters_.poi_in;
    } else {
      ++counters_.poi_rejected;
    }
  }
  // HEARTBEAT / SET_ATTITUDE_TARGET from the peer: nothing to do.
}

template <typename S>
StateEstimate<S> UdpBoardIo<S>::latestEstimate() {
  poll();
  StateEstimate<S> est = estimate_;
  if (estimate_rx_s_ < 0.0 || clock_.now_s() - estimate_rx_s_ > params_.estimate_timeout_s) {
    est.valid = false;
  }
  return est;
}

template <typename S>
PoiMeasurement<S> UdpBoardIo<S>::latestPoi() {
  poll();
  PoiMeasurement<S> poi = poi_;
  if (poi_rx_s_ < 0.0 || clock_.now_s() - poi_rx_s_ > params_.estimate_timeout_s) poi.valid = false;
  return poi;
}

template <typename S>
bool UdpBoardIo<S>::commanding() const {
  return valid_estimate_rx_s_ >= 0.0 &&
         clock_.now_s() - valid_estimate_rx_s_ <= params_.command_timeout_s;
}

template <typename S>
bool UdpBoardIo<S>::sendFrame(const std::uint8_t* data, std::size_t n) {
  if (fd_ < 0 || !have_remote_ || n == 0) {
    ++counters_.send_errors;
    return false;
  }
  const ssize_t sent = ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&remote_), sizeof remote_);
  if (sent != static_cast<ssize_t>(n)) {
    if (sent < 0) last_errno_ = errno;
    ++counters_.send_errors;
    return false;
  }
  return true;
}

template <typename S>
Status UdpBoardIo<S>::sendCommand(const RateCommand<S>& cmd) {
  if (fd_ < 0) return Status::kNotInitialised;
  poll();  // the freshest estimate time decides whether we may still command
  const double now_s = clock_.now_s();
  std::uint8_t out[kMaxFrameLength];
  const bool live = commanding();

  if (now_s - last_heartbeat_s_ >= params_.heartbeat_period_s) {
    Heartbeat hb;
    hb.type = 18;                           // MAV_TYPE_ONBOARD_CONTROLLER
    hb.autopilot = 8;                       // MAV_AUTOPILOT_INVALID
    hb.system_status = companionState(valid_estimate_rx_s_ >= 0.0, live);
    if (sendFrame(out, encoder_.encode(hb, out, sizeof out))) ++counters_.heartbeats_out;
    last_heartbeat_s_ = now_s;
  }
  if (!live) {
    ++counters_.commands_withheld;
    return Status::kOk;  // withholding is the intended behaviour, not an error of the caller
  }
  if (cmd.source == CommandSource::kIdle) {
    ++counters_.idle_withheld;
    return Status::kOk;
  }
  SetAttitudeTarget sp;
  const auto time_boot_ms = static_cast<std::uint32_t>(clock_.now_ns() / 1000000);
  const Status st = rateCommandToAttitudeTarget(cmd, params_.thrust_map, time_boot_ms,
                                                params_.target_system, params_.target_component, sp);
  if (st != Status::kOk) {
    ++counters_.commands_rejected;
    return st;
  }
  if (sendFrame(out, encoder_.encode(sp, out, sizeof out))) ++counters_.setpoints_out;
  return Status::kOk;
}

template class UdpBoardIo<float>;
template class UdpBoardIo<double>;

}  // namespace mavlink
}  // namespace pampc
