#include "hal/linux/mavlink/udp_board_io.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

#include "hal/linux/mavlink/socket_rx_time.hpp"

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
      !(params.vehicle_mode_timeout_s > 0.0) || !(params.ground_heartbeat_timeout_s > 0.0) ||
      (params.gcs_system != 0 && params.gcs_system == params.target_system) ||
      params.max_datagrams_per_poll <= 0 || params.receive_buffer_bytes < 0 ||
      params.stamp_source > StampSource::kSenderTimesync || params.poi_stamp_source > StampSource::kBoardMonotonic ||
      !(params.stamp_future_tolerance_s > 0.0 && params.stamp_future_tolerance_s <= 1.0) ||
      !(params.stamp_max_age_s > 0.0 && params.stamp_max_age_s <= 10.0) || !params.time_sync.valid()) {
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
  // Without the kernel's stamps a TIMESYNC answer is timed when read (counted: rx_time_unknown).
  if (params.kernel_rx_time) (void)enableRxTimestamps(fd);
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
  time_sync_.reset(params.time_sync);
  stamp_limits_.future_tolerance_ns = static_cast<std::int64_t>(params.stamp_future_tolerance_s * 1e9);
  stamp_limits_.max_age_ns = static_cast<std::int64_t>(params.stamp_max_age_s * 1e9);
  vehicle_mode_ = Px4VehicleMode{};
  vehicle_mode_rx_s_ = gcs_rx_s_ = -1.0;
  have_gcs_ = false;
  request_head_ = request_count_ = 0;
  param_head_ = param_count_ = 0;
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
    std::int64_t delay_ns = -1;
    const ssize_t n = params_.kernel_rx_time
                          ? receiveWithDelay(fd_, datagram, sizeof datagram, from, delay_ns)
                          : ::recvfrom(fd_, datagram, sizeof datagram, 0,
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
    datagram_delay_ns_ = delay_ns;
    parser_.parse(datagram, static_cast<std::size_t>(n),
                  [&](const Frame& frame) { handleFrame(frame, from); });
  }
}

template <typename S>
void UdpBoardIo<S>::handleFrame(const Frame& frame, const sockaddr_in& from) {
  if (params_.gcs_system != 0 && frame.sysid == params_.gcs_system) {
    handleGroundFrame(frame, from);
    return;
  }
  if (!params_.accept_any_system && frame.sysid != params_.target_system) {
    ++counters_.frames_wrong_system;
    return;
  }
  const bool from_flight_controller = frame.compid == params_.target_component;
  if (!fixed_remote_ && from_flight_controller) {  // answer the flight controller, no one else
    remote_ = from;
    have_remote_ = true;
  }
  const std::int64_t now_ns = clock_.now_ns();
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  Odometry odo;
  PampcPoi poi;
  Timesync sync;
  const bool is_odometry = frame.msgid == MessageTraits<Odometry>::def.id;
  const bool is_poi = frame.msgid == MessageTraits<PampcPoi>::def.id;
  if ((is_odometry && params_.estimate_compid != 0 && frame.compid != params_.estimate_compid) ||
      (is_poi && params_.poi_compid != 0 && frame.compid != params_.poi_compid)) {
    ++counters_.frames_wrong_component;
    return;
  }
  if (decode(frame, odo)) {
    StateEstimate<S> est;
    bool from_sender = false;
    double stamp_s = 0.0;
    if (!stampFor(params_.stamp_source, odo.time_usec, now_ns, from_sender, stamp_s)) {
      ++counters_.odometry_rejected;  // and the reason's counter
    } else if (odometryToEstimate(odo, static_cast<S>(stamp_s), est) == Status::kOk) {
      estimate_ = est;
      estimate_rx_s_ = now_s;
      if (est.valid) valid_estimate_rx_s_ = now_s;
      ++counters_.odometry_in;
      ++(from_sender ? counters_.odometry_stamped_sender : counters_.odometry_stamped_reception);
    } else {
      ++counters_.odometry_rejected;
    }
  } else if (decode(frame, poi)) {
    PoiMeasurement<S> m;
    bool from_sender = false;
    double stamp_s = 0.0;
    if (!stampFor(params_.poi_stamp_source, poi.time_usec, now_ns, from_sender, stamp_s)) {
      ++counters_.poi_rejected;
    } else if (poiToMeasurement(poi, static_cast<S>(stamp_s), m) == Status::kOk) {
      poi_ = m;
      poi_rx_s_ = now_s;
      ++counters_.poi_in;
      ++(from_sender ? counters_.poi_stamped_sender : counters_.poi_stamped_reception);
    } else {
      ++counters_.poi_rejected;
    }
  } else if (decode(frame, sync)) {
    handleTimesync(sync, frame, from, now_ns);
  }
  Heartbeat hb;
  if (from_flight_controller && frame.sysid == params_.target_system && decode(frame, hb)) {
    vehicle_mode_ = px4VehicleMode(hb);
    vehicle_mode_rx_s_ = now_s;
    ++counters_.vehicle_heartbeats_in;
  }
  // SET_ATTITUDE_TARGET echoes and the rest: nothing to do.
}

template <typename S>
bool UdpBoardIo<S>::stampFor(StampSource source, std::uint64_t time_usec, std::int64_t now_ns,
                             bool& from_sender, double& stamp_s) {
  // Reception: the same expression as before issue 12, bit for bit.
  from_sender = false;
  stamp_s = static_cast<double>(now_ns) * 1e-9 - stamp_epoch_s_;
  std::int64_t offset_ns = 0;
  if (source == StampSource::kSenderTimesync) {
    if (!time_sync_.synced(now_ns)) return true;  // not yet (or no longer): reception, counted
    offset_ns = time_sync_.offsetNs();
  } else if (source == StampSource::kBoardMonotonic) {
    offset_ns = params_.board_monotonic_epoch_ns;
  } else {
    return true;
  }
  // The sync's own error is at most half the round trip of the sample in use: a fresh estimate
  // may look that much in the future without being so.
  StampLimits limits = stamp_limits_;
  if (source == StampSource::kSenderTimesync && time_sync_.bestRttNs() > 0) {
    limits.future_tolerance_ns += time_sync_.bestRttNs() / 2;
  }
  std::int64_t board_ns = 0;
  switch (mapStamp(time_usec, offset_ns, now_ns, limits, board_ns)) {
    case StampVerdict::kMapped:
      from_sender = true;
      stamp_s = static_cast<double>(board_ns) * 1e-9 - stamp_epoch_s_;
      return true;
    case StampVerdict::kZero: ++counters_.stamps_refused_zero; return false;
    case StampVerdict::kFuture: ++counters_.stamps_refused_future; return false;
    case StampVerdict::kStale: ++counters_.stamps_refused_stale; return false;
  }
  return false;
}

template <typename S>
void UdpBoardIo<S>::handleTimesync(const Timesync& m, const Frame& frame, const sockaddr_in& from,
                                   std::int64_t now_ns) {
  if (m.tc1 == 0) {  // a request: answer with our time, to whoever of the vehicle asked
    if ((m.target_system != 0 && m.target_system != params_.sysid) ||
        (m.target_component != 0 && m.target_component != params_.compid)) {
      ++counters_.timesync_requests_not_for_us;
      return;
    }
    Timesync answer;
    answer.tc1 = now_ns > 0 ? now_ns : 1;  // tc1 = 0 would read as another request
    answer.ts1 = m.ts1;
    answer.target_system = frame.sysid;
    answer.target_component = frame.compid;
    std::uint8_t out[kMaxFrameLength];
    if (sendFrameTo(from, out, encoder_.encode(answer, out, sizeof out))) ++counters_.timesync_answers_out;
    return;
  }
  // An answer: only the flight controller's counts (it is the clock ODOMETRY is stamped with).
  if (frame.sysid != params_.target_system || frame.compid != params_.target_component) return;
  const bool for_us = (m.target_system == 0 && m.target_component == 0) ||
                      (m.target_system == params_.sysid && m.target_component == params_.compid);
  std::int64_t rx_ns = now_ns;
  if (datagram_delay_ns_ >= 0) {
    rx_ns = now_ns - datagram_delay_ns_;
  } else if (params_.kernel_rx_time) {
    ++counters_.rx_time_unknown;
  }
  (void)time_sync_.onAnswer(m.tc1, m.ts1, rx_ns, for_us);
}

template <typename S>
void UdpBoardIo<S>::sendTimesyncRequest(std::int64_t now_ns) {
  const bool needed = params_.stamp_source == StampSource::kSenderTimesync ||
                      params_.poi_stamp_source == StampSource::kSenderTimesync;
  // No peer yet: nothing to ask (and no request left pending that nobody received).
  if (!needed || !have_remote_ || !time_sync_.requestDue(now_ns)) return;
  Timesync request;
  request.tc1 = 0;
  request.target_system = params_.target_system;
  request.target_component = params_.target_component;
  // ts1 read as late as possible: the time the request leaves.
  request.ts1 = time_sync_.makeRequest(clock_.now_ns());
  std::uint8_t out[kMaxFrameLength];
  (void)sendFrame(out, encoder_.encode(request, out, sizeof out));
}

template <typename S>
void UdpBoardIo<S>::handleGroundFrame(const Frame& frame, const sockaddr_in& from) {
  Heartbeat hb;
  if (decode(frame, hb)) {
    gcs_ = from;
    have_gcs_ = true;
    gcs_rx_s_ = clock_.now_s();
    ++counters_.gcs_heartbeats_in;
    return;
  }
  // A request must be addressed to us (our compid or all); its sender is then the ground
  // station's address, where the answers go.
  const auto accept = [this, &from](std::uint8_t system, std::uint8_t component) {
    if (system != params_.sysid || (component != params_.compid && component != 0)) {
      ++counters_.gcs_frames_not_for_us;
      return false;
    }
    gcs_ = from;
    have_gcs_ = true;
    return true;
  };
  CommandLong cmd;
  SetPositionTargetLocalNed target;
  ParamRequestList list;
  ParamRequestRead read;
  ParamSet set;
  PampcTrajectory traj;
  if (decode(frame, traj)) {
    if (!accept(traj.target_system, traj.target_component)) return;
    OperatorRequest<S> r;
    r.link_command = 0;  // not a command: refusals go as STATUSTEXT
    r.speed_m_s = static_cast<S>(traj.speed);
    if (traj.kind == kTrajectoryKindCircle) {
      r.kind = OperatorRequestKind::kCircle;
      r.position_m = frames::nedToEnu(Vec3<S>(S(traj.x[0]), S(traj.y[0]), S(traj.z[0])));
      r.radius_m = static_cast<S>(traj.radius);
      r.laps = static_cast<S>(traj.laps);
      r.heading = traj.yaw_mode == 1 ? CircleHeading::kAlongPath : CircleHeading::kFaceCentre;
    } else if (traj.kind == kTrajectoryKindWaypoints && traj.count >= 1 && traj.count <= kTrajectoryPoints) {
      r.kind = OperatorRequestKind::kWaypoints;
      r.waypoint_count = traj.count;
      for (int i = 0; i < traj.count; ++i) {
        r.waypoint_m[i] = frames::nedToEnu(Vec3<S>(S(traj.x[i]), S(traj.y[i]), S(traj.z[i])));
        r.waypoint_use_yaw[i] = std::isfinite(traj.heading[i]);
        r.waypoint_yaw_rad[i] = r.waypoint_use_yaw[i] ? frames::headingToYawEnu(static_cast<S>(traj.heading[i])) : S(0);
      }
    } else {
      ++counters_.requests_rejected;
      sendStatusText(kMavSeverityWarning, "pampc: trajectory refused: kind 1 (circle) or 2 (1 to 8 waypoints)");
      return;
    }
    if (!queueRequest(r)) sendStatusText(kMavSeverityWarning, "pampc: trajectory refused: request queue full");
  } else if (decode(frame, list)) {
    if (!accept(list.target_system, list.target_component)) return;
    hal::ParamRequest r;
    r.kind = hal::ParamRequestKind::kList;
    (void)queueParamRequest(r);
  } else if (decode(frame, read)) {
    if (!accept(read.target_system, read.target_component)) return;
    hal::ParamRequest r;
    r.kind = hal::ParamRequestKind::kRead;
    r.index = read.param_index;
    std::memcpy(r.id, read.param_id, paramIdLength(read.param_id));
    (void)queueParamRequest(r);
  } else if (decode(frame, set)) {
    if (!accept(set.target_system, set.target_component)) return;
    hal::ParamRequest r;
    r.kind = hal::ParamRequestKind::kSet;
    std::memcpy(r.id, set.param_id, paramIdLength(set.param_id));
    r.value = static_cast<double>(set.param_value);
    if (set.param_type != kMavParamTypeReal32) {
      ++counters_.param_requests_dropped;
      refuseParam(r.id, "parameters are REAL32 (switches and counts as 0.0, 1.0, ...)");
      return;
    }
    (void)queueParamRequest(r);
  } else if (decode(frame, cmd)) {
    if (!accept(cmd.target_system, cmd.target_component)) return;
    OperatorRequest<S> r;
    r.link_command = cmd.command;
    switch (cmd.command) {
      case kMavCmdNavTakeoff: r.kind = OperatorRequestKind::kTakeoff; break;
      case kMavCmdNavLand: r.kind = OperatorRequestKind::kLand; break;
      case kMavCmdNavLoiterUnlim: r.kind = OperatorRequestKind::kHold; break;
      default:
        ++counters_.requests_rejected;
        sendAck(cmd.command, kMavResultUnsupported);
        return;
    }
    if (!queueRequest(r)) sendAck(cmd.command, kMavResultTemporarilyRejected);
  } else if (decode(frame, target)) {
    if (!accept(target.target_system, target.target_component)) return;
    HoverGoal<S> goal;
    const Status st = positionTargetToHoverGoal(target, goal);
    if (st != Status::kOk) {
      ++counters_.requests_rejected;
      sendStatusText(kMavSeverityWarning,
                     st == Status::kNonFiniteInput
                         ? "pampc: goal refused: not finite"
                         : "pampc: goal refused: only LOCAL_NED position (+ yaw) setpoints are flown");
      return;
    }
    OperatorRequest<S> r;
    r.kind = OperatorRequestKind::kGoal;
    r.position_m = goal.position_enu_m;
    r.use_yaw = goal.hold_heading;
    r.yaw_rad = goal.yaw_enu_rad;
    r.link_command = 0;  // a setpoint: no COMMAND_ACK in MAVLink; refusals go as STATUSTEXT
    if (!queueRequest(r)) sendStatusText(kMavSeverityWarning, "pampc: goal refused: request queue full");
  }
}

template <typename S>
bool UdpBoardIo<S>::queueRequest(const OperatorRequest<S>& r) {
  if (request_count_ >= kRequestQueue) {
    ++counters_.requests_rejected;
    return false;
  }
  requests_[(request_head_ + request_count_) % kRequestQueue] = r;
  ++request_count_;
  ++counters_.requests_in;
  return true;
}

template <typename S>
bool UdpBoardIo<S>::queueParamRequest(const hal::ParamRequest& r) {
  if (param_count_ >= kParamQueue) {
    ++counters_.param_requests_dropped;  // the ground station repeats an unanswered request
    return false;
  }
  param_requests_[(param_head_ + param_count_) % kParamQueue] = r;
  ++param_count_;
  ++counters_.param_requests_in;
  return true;
}

template <typename S>
bool UdpBoardIo<S>::nextParamRequest(hal::ParamRequest& out) {
  poll();
  if (param_count_ == 0) return false;
  out = param_requests_[param_head_];
  param_head_ = (param_head_ + 1) % kParamQueue;
  --param_count_;
  return true;
}

template <typename S>
void UdpBoardIo<S>::sendParamValue(const char* id, double value, int index, int count) {
  if (!have_gcs_) return;
  ParamValue v;
  (void)setParamId(v.param_id, id);
  v.param_value = static_cast<float>(value);
  v.param_index = static_cast<std::uint16_t>(index);
  v.param_count = static_cast<std::uint16_t>(count);
  v.param_type = kMavParamTypeReal32;
  std::uint8_t out[kMaxFrameLength];
  if (sendFrameTo(gcs_, out, encoder_.encode(v, out, sizeof out))) ++counters_.param_values_out;
}

template <typename S>
void UdpBoardIo<S>::refuseParam(const char* id, const char* reason) {
  char text[200];
  std::snprintf(text, sizeof text, "pampc: parameter %s refused: %s", id != nullptr ? id : "?",
                reason != nullptr ? reason : "");
  sendStatusText(kMavSeverityWarning, text);
}

template <typename S>
void UdpBoardIo<S>::pushTelemetry(const hal::TelemetryRecord<S>& r) {
  if (!have_gcs_) return;
  const PampcTelemetry m = telemetryToMessage(r);
  std::uint8_t out[kMaxFrameLength];
  if (sendFrameTo(gcs_, out, encoder_.encode(m, out, sizeof out))) ++counters_.telemetry_out;
}

template <typename S>
bool UdpBoardIo<S>::nextRequest(OperatorRequest<S>& out) {
  poll();
  if (request_count_ == 0) return false;
  out = requests_[request_head_];
  request_head_ = (request_head_ + 1) % kRequestQueue;
  --request_count_;
  return true;
}

template <typename S>
VehicleModeReport UdpBoardIo<S>::vehicleMode() const {
  VehicleModeReport r;
  const double now_s = clock_.now_s();
  r.known = vehicle_mode_rx_s_ >= 0.0 && now_s - vehicle_mode_rx_s_ <= params_.vehicle_mode_timeout_s;
  r.armed = r.known && vehicle_mode_.armed;
  r.offboard = r.known && vehicle_mode_.offboard;
  r.ground_link_alive = params_.gcs_system == 0 ||
                        (gcs_rx_s_ >= 0.0 && now_s - gcs_rx_s_ <= params_.ground_heartbeat_timeout_s);
  return r;
}

template <typename S>
void UdpBoardIo<S>::answerRequest(const OperatorRequest<S>& request, Status result, const char* reason) {
  if (request.link_command != 0)
    sendAck(request.link_command, result == Status::kOk ? kMavResultAccepted : kMavResultDenied);
  if (result != Status::kOk) {
    char text[160];
    std::snprintf(text, sizeof text, "pampc: %s", reason != nullptr ? reason : "refused");
    sendStatusText(kMavSeverityWarning, text);
  }
}

template <typename S>
void UdpBoardIo<S>::announceMode(OperatorMode from, OperatorMode to, const char* reason) {
  char text[200];
  std::snprintf(text, sizeof text, "pampc: %s -> %s: %s", operatorModeName(from), operatorModeName(to),
                reason != nullptr ? reason : "");
  const bool bad = to == OperatorMode::kLost;
  sendStatusText(bad ? kMavSeverityCritical : kMavSeverityInfo, text);
}

template <typename S>
void UdpBoardIo<S>::sendAck(std::uint16_t command, std::uint8_t result) {
  if (!have_gcs_) return;
  CommandAck ack;
  ack.command = command;
  ack.result = result;
  ack.target_system = params_.gcs_system;
  std::uint8_t out[kMaxFrameLength];
  if (sendFrameTo(gcs_, out, encoder_.encode(ack, out, sizeof out))) ++counters_.acks_out;
}

template <typename S>
void UdpBoardIo<S>::sendStatusText(std::uint8_t severity, const char* text) {
  const std::size_t length = std::strlen(text);
  const bool chunked = length > kStatusTextLength;
  if (chunked && ++status_text_id_ == 0) status_text_id_ = 1;  // 0 means a single chunk
  std::uint8_t out[kMaxFrameLength];
  for (std::size_t start = 0, seq = 0; start < length || (length == 0 && seq == 0);
       start += kStatusTextLength, ++seq) {
    StatusText m;
    m.severity = severity;
    char chunk[kStatusTextLength + 1] = {};
    std::strncpy(chunk, text + start, kStatusTextLength);
    setStatusText(m, chunk);
    m.id = chunked ? status_text_id_ : 0;
    m.chunk_seq = static_cast<std::uint8_t>(seq);
    const std::size_t n = encoder_.encode(m, out, sizeof out);
    bool sent = false;
    if (have_gcs_) sent = sendFrameTo(gcs_, out, n) || sent;
    if (have_remote_) sent = sendFrameTo(remote_, out, n) || sent;
    if (sent) ++counters_.status_texts_out;
    if (length == 0) break;
  }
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
void UdpBoardIo<S>::setStampEpoch(double epoch_s) {
  const S shift = static_cast<S>(epoch_s - stamp_epoch_s_);
  estimate_.stamp_s -= shift;
  poi_.stamp_s -= shift;
  stamp_epoch_s_ = epoch_s;
}

template <typename S>
bool UdpBoardIo<S>::commanding() const {
  return valid_estimate_rx_s_ >= 0.0 &&
         clock_.now_s() - valid_estimate_rx_s_ <= params_.command_timeout_s;
}

template <typename S>
bool UdpBoardIo<S>::sendFrame(const std::uint8_t* data, std::size_t n) {
  if (!have_remote_) {
    ++counters_.send_errors;
    return false;
  }
  return sendFrameTo(remote_, data, n);
}

template <typename S>
bool UdpBoardIo<S>::sendFrameTo(const sockaddr_in& to, const std::uint8_t* data, std::size_t n) {
  if (fd_ < 0 || n == 0) {
    ++counters_.send_errors;
    return false;
  }
  const ssize_t sent = ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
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
  sendTimesyncRequest(clock_.now_ns());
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
