// The board's I/O to the estimator and the flight controller over MAVLink v2 / UDP, in PX4's
// offboard convention. Implements the HAL's EstimateSource, PoiSource and CommandSink.
//
//   in : ODOMETRY (331)  -> latestEstimate()      PAMPC_POI (44100) -> latestPoi()
//   out: SET_ATTITUDE_TARGET (82) on every sendCommand(), HEARTBEAT (0) once per
//        heartbeat_period_s, sent from inside sendCommand().
//
// No thread of its own: the socket is non-blocking and is drained when the loop asks for the
// estimate; setpoints and heartbeats go out only when the loop calls sendCommand(). So the
// setpoint stream (PX4's proof of life for offboard mode) stops when the control loop stops:
// a hung solver cannot be hidden by a heartbeat thread.
//
// Timeouts (HAL clock):
//   estimate_timeout_s : no ODOMETRY for this long -> latestEstimate().valid = false, so the
//                        app falls back (its own staleness check may be tighter).
//   command_timeout_s  : no valid estimate for this long -> SET_ATTITUDE_TARGET is no longer
//                        sent (heartbeats go on: the companion is alive, but it commands
//                        nothing). PX4 then leaves offboard after its COM_OF_LOSS_T (1 s
//                        default) and runs its failsafe. Streaming resumes with the estimate.
// Commands with source kIdle (controller not initialised: minimum thrust, zero rates) are not
// sent either: streaming them would let PX4 enter offboard and drop the vehicle; without a
// setpoint stream PX4 refuses the switch to offboard and keeps its own mode.
// PX4 wants offboard setpoints faster than 2 Hz; the 100 Hz control loop gives 100 Hz.
//
// Who is listened to and who is answered (issue 15; before, any host and system id was
// accepted and setpoints went to whoever sent the last valid frame: 3 forged ODOMETRY frames
// from system 42 reaching a tick gave full-scale commands, and a ground station's heartbeats
// diverted the setpoint stream):
//   - frames of another system than target_system (the vehicle) are dropped and counted,
//     unless accept_any_system (a bench set-up only);
//   - ODOMETRY only from estimate_compid, PAMPC_POI only from poi_compid (0: any component of
//     the vehicle); other frames of the vehicle (heartbeats, setpoint echoes) are ignored;
//   - with accept_address, datagrams from any other host are dropped and counted;
//   - setpoints go to remote_address when given, else to the address of the flight controller
//     itself (the last frame from target_system / target_component), never to another sender.
//
// The operator's link (hal::OperatorLink, issue 13; docs/px4-offboard.md):
//   in : HEARTBEAT of the flight controller (target_system / target_component) -> PX4's mode
//        (armed, offboard), unknown after vehicle_mode_timeout_s without one;
//        from the ground station (gcs_system, when not 0; frames addressed to our sysid and to
//        our compid or 0): HEARTBEAT (the ground link), COMMAND_LONG MAV_CMD_NAV_TAKEOFF /
//        NAV_LAND / NAV_LOITER_UNLIM (hold), SET_POSITION_TARGET_LOCAL_NED (a hover goal:
//        position + yaw, or position with yaw ignored, LOCAL_NED; converted to ENU here),
//        PAMPC_TRAJECTORY (a circle or waypoints, pampc.xml; converted to ENU here).
//        Requests wait in a queue of kRequestQueue for the next control tick.
//   out: COMMAND_ACK to the ground station for each COMMAND_LONG (ACCEPTED, DENIED with the
//        reason in a STATUSTEXT, UNSUPPORTED for another command, TEMPORARILY_REJECTED when the
//        queue is full); STATUSTEXT for every mode change and every refusal, to the ground
//        station and to the flight controller (which forwards it to its own ground station
//        when its MAVLink forwarding is on), in 50-byte chunks.
//   With gcs_system = 0 (the default) no ground-station frame is accepted (dropped as frames
//   of another system, as before) and the ground link counts as alive.
//
// The parameter protocol (hal::ParameterLink; ids: firmware/app/parameter_ids.hpp), from the
// ground station, addressed to our compid or to all (0): PARAM_REQUEST_LIST, PARAM_REQUEST_READ,
// PARAM_SET are queued (kParamQueue) for the app, which answers between ticks; each answer is
// a PARAM_VALUE to the ground station, every value as MAV_PARAM_TYPE_REAL32 (switches and
// counts as 0.0, 1.0, ...; a PARAM_SET of another type is refused), and a refusal adds a
// STATUSTEXT with the reason.
//
// Telemetry (hal::TelemetrySink): PAMPC_TELEMETRY (pampc.xml) to the ground station.
#pragma once

#include <cstdint>

#include <netinet/in.h>

#include "firmware/common/status.hpp"
#include "hal/interfaces/clock.hpp"
#include "hal/interfaces/command_sink.hpp"
#include "hal/interfaces/estimate_source.hpp"
#include "hal/interfaces/operator_link.hpp"
#include "hal/interfaces/parameter_link.hpp"
#include "hal/interfaces/telemetry_sink.hpp"
#include "hal/interfaces/poi_source.hpp"
#include "hal/linux/mavlink/frame.hpp"
#include "hal/linux/mavlink/px4_adapter.hpp"
#include "hal/linux/mavlink/stamp_map.hpp"
#include "hal/linux/mavlink/time_sync.hpp"

namespace pampc {
namespace mavlink {

template <typename S>
struct UdpLinkParams {
  const char* bind_address = "0.0.0.0";  // IPv4 dotted quad
  std::uint16_t bind_port = 14540;       // PX4's default offboard-API port on the companion
  const char* remote_address = nullptr;  // nullptr: answer the flight controller's own address
  std::uint16_t remote_port = 14580;     // used with remote_address
  std::uint8_t sysid = 1;                // our MAVLink system id (same system as the vehicle)
  std::uint8_t compid = 191;             // MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t target_system = 1;        // PX4's system / component id
  std::uint8_t target_component = 1;
  double estimate_timeout_s = 0.1;
  double command_timeout_s = 0.5;        // < COM_OF_LOSS_T (1 s): we stop before PX4 gives up
  double heartbeat_period_s = 1.0;
  int max_datagrams_per_poll = 64;       // bounds the work of one poll
  bool accept_any_system = false;        // true: frames of every system id (bench only)
  std::uint8_t estimate_compid = 0;      // ODOMETRY only from this component (0: any)
  std::uint8_t poi_compid = 0;           // PAMPC_POI only from this component (0: any)
  const char* accept_address = nullptr;  // IPv4: only datagrams from this host (nullptr: any)
  std::uint8_t gcs_system = 0;           // the ground station's system id (0: none listened to)
  double vehicle_mode_timeout_s = 3.0;   // PX4's mode is unknown this long after its HEARTBEAT
  double ground_heartbeat_timeout_s = 3.0;  // the ground link is lost this long after its HEARTBEAT
  // SO_RCVBUF asked for (the kernel caps it at net.core.rmem_max; receiveBufferBytes() says
  // what it gave): the default ~200 kB dropped ~700 of a burst of 1000 datagrams.
  int receive_buffer_bytes = 1 << 20;
  Px4ThrustMap<S> thrust_map{};
  // Stamps (the header's "Stamps"): StampSource values.
  StampSource stamp_source = StampSource::kSenderTimesync;  // ODOMETRY: reception or time_usec via TIMESYNC
  StampSource poi_stamp_source = StampSource::kReception;   // PAMPC_POI: also the board's CLOCK_MONOTONIC
  std::int64_t board_monotonic_epoch_ns = 0;  // CLOCK_MONOTONIC at the HAL clock's 0 (MonotonicClock::epochRawNs())
  double stamp_future_tolerance_s = 0.005;
  double stamp_max_age_s = 0.5;
  bool kernel_rx_time = true;            // time TIMESYNC answers by the kernel's arrival stamp
  TimeSyncParams time_sync{};
};

struct UdpLinkCounters {
  std::uint32_t datagrams_in = 0;
  std::uint32_t odometry_in = 0;
  std::uint32_t odometry_rejected = 0;    // conversion refused (frame, non-finite)
  std::uint32_t poi_in = 0;
  std::uint32_t poi_rejected = 0;
  std::uint32_t setpoints_out = 0;
  std::uint32_t heartbeats_out = 0;
  std::uint32_t commands_withheld = 0;    // sendCommand() calls that sent no setpoint (timeout)
  std::uint32_t idle_withheld = 0;        // kIdle commands (controller not initialised): not sent
  std::uint32_t commands_rejected = 0;    // non-finite command refused
  std::uint32_t send_errors = 0;          // sendto failed / would block / no peer yet
  std::uint32_t frames_wrong_system = 0;     // dropped: another system id than the vehicle's
  std::uint32_t frames_wrong_component = 0;  // dropped: ODOMETRY / PAMPC_POI from another component
  std::uint32_t datagrams_wrong_address = 0; // dropped: not from accept_address
  std::uint32_t vehicle_heartbeats_in = 0;   // the flight controller's HEARTBEAT
  std::uint32_t gcs_heartbeats_in = 0;
  std::uint32_t requests_in = 0;             // requests queued for the app
  std::uint32_t requests_rejected = 0;       // refused here: unsupported, bad goal, queue full
  std::uint32_t gcs_frames_not_for_us = 0;   // ground-station frames addressed to someone else
  std::uint32_t acks_out = 0;
  std::uint32_t status_texts_out = 0;        // STATUSTEXT chunks sent
  std::uint32_t param_requests_in = 0;       // PARAM_REQUEST_LIST / READ / SET queued
  std::uint32_t param_requests_dropped = 0;  // queue full, or a PARAM_SET not REAL32
  std::uint32_t param_values_out = 0;
  std::uint32_t telemetry_out = 0;
  // Stamps: which one each accepted frame got, and the refusals (ODOMETRY and PAMPC_POI).
  std::uint32_t odometry_stamped_sender = 0;     // time of validity from time_usec
  std::uint32_t odometry_stamped_reception = 0;  // stamp_source 0, or not synced yet
  std::uint32_t poi_stamped_sender = 0;
  std::uint32_t poi_stamped_reception = 0;
  std::uint32_t stamps_refused_zero = 0;         // time_usec == 0
  std::uint32_t stamps_refused_future = 0;
  std::uint32_t stamps_refused_stale = 0;
  std::uint32_t timesync_answers_out = 0;        // answers to the flight controller's requests
  std::uint32_t timesync_requests_not_for_us = 0;
  std::uint32_t rx_time_unknown = 0;             // TIMESYNC answers timed at reading (no kernel stamp)
};

// The HEARTBEAT's system_status (MAV_STATE): STANDBY (3) until a valid estimate has arrived
// (booted and ready; nothing to command with yet), ACTIVE (4) while commanding, CRITICAL (5)
// once the estimate it commanded with is lost (issue 13: it said CRITICAL before any estimate).
constexpr std::uint8_t companionState(bool had_valid_estimate, bool commanding) {
  return commanding ? 4 : (had_valid_estimate ? 5 : 3);
}

template <typename S>
class UdpBoardIo final : public hal::EstimateSource<S>,
                         public hal::PoiSource<S>,
                         public hal::CommandSink<S>,
                         public hal::OperatorLink<S>,
                         public hal::ParameterLink<S>,
                         public hal::TelemetrySink<S> {
 public:
  explicit UdpBoardIo(const hal::Clock& clock) : clock_(clock) {}
  ~UdpBoardIo();
  UdpBoardIo(const UdpBoardIo&) = delete;
  UdpBoardIo& operator=(const UdpBoardIo&) = delete;

  // Opens and binds the socket. kInvalidArgument for a bad address / parameter or when the
  // socket cannot be bound (errno() tells why).
  Status open(const UdpLinkParams<S>& params);
  void close();
  bool isOpen() const { return fd_ >= 0; }
  int lastErrno() const { return last_errno_; }
  std::uint16_t boundPort() const { return bound_port_; }
  int receiveBufferBytes() const { return receive_buffer_bytes_; }  // as the kernel set it

  // Drains the socket (non-blocking, bounded). latestEstimate() and latestPoi() call it.
  void poll();

  StateEstimate<S> latestEstimate() override;
  PoiMeasurement<S> latestPoi() override;
  Status sendCommand(const RateCommand<S>& cmd) override;
  bool closesRateLoop() const override { return true; }

  // hal::OperatorLink
  bool nextRequest(OperatorRequest<S>& out) override;
  VehicleModeReport vehicleMode() const override;
  void answerRequest(const OperatorRequest<S>& request, Status result, const char* reason) override;
  void announceMode(OperatorMode from, OperatorMode to, const char* reason) override;
  static constexpr int kRequestQueue = 8;

  // hal::ParameterLink
  bool nextParamRequest(hal::ParamRequest& out) override;
  void sendParamValue(const char* id, double value, int index, int count) override;
  void refuseParam(const char* id, const char* reason) override;
  static constexpr int kParamQueue = 8;

  // hal::TelemetrySink: PAMPC_TELEMETRY to the ground station (positions in LOCAL_NED); nothing
  // before a ground station was heard.
  void pushTelemetry(const hal::TelemetryRecord<S>& record) override;

  // The app time's epoch on the HAL clock (app_time_base.hpp): stamps are HAL seconds minus it.
  // A new epoch moves the stamps already stored with it. 0 (the default): HAL seconds.
  void setStampEpoch(double epoch_s);

  // True while setpoints go out (a valid estimate within command_timeout_s).
  bool commanding() const;
  const UdpLinkCounters& counters() const { return counters_; }
  // The flight controller's clock: synced?, offset (its clock minus the HAL clock, ns), rtt.
  const TimeSync& timeSync() const { return time_sync_; }
  bool timeSynced() const { return time_sync_.synced(clock_.now_ns()); }
  const ParserStats& parserStats() const { return parser_.stats(); }

 private:
  void handleFrame(const Frame& frame, const sockaddr_in& from);
  void handleGroundFrame(const Frame& frame, const sockaddr_in& from);
  void handleTimesync(const Timesync& m, const Frame& frame, const sockaddr_in& from, std::int64_t now_ns);
  // The stamp of a frame of `source` with time_usec read at now_ns; false: refused (counted).
  bool stampFor(StampSource source, std::uint64_t time_usec, std::int64_t now_ns, bool& from_sender,
                double& stamp_s);
  void sendTimesyncRequest(std::int64_t now_ns);
  bool queueRequest(const OperatorRequest<S>& r);
  bool sendFrame(const std::uint8_t* data, std::size_t n);
  bool sendFrameTo(const sockaddr_in& to, const std::uint8_t* data, std::size_t n);
  void sendAck(std::uint16_t command, std::uint8_t result);
  // STATUSTEXT of severity with `text` in 50-byte chunks, to the ground station (if known) and
  // to the flight controller.
  void sendStatusText(std::uint8_t severity, const char* text);

  const hal::Clock& clock_;
  UdpLinkParams<S> params_{};
  int fd_ = -1;
  int last_errno_ = 0;
  std::uint16_t bound_port_ = 0;
  int receive_buffer_bytes_ = 0;
  sockaddr_in accept_from_{};
  bool filter_address_ = false;
  sockaddr_in remote_{};
  bool have_remote_ = false;
  bool fixed_remote_ = false;

  Parser parser_{};
  TimeSync time_sync_{};
  StampLimits stamp_limits_{};
  std::int64_t datagram_delay_ns_ = -1;  // of the datagram being parsed: since its arrival (-1: unknown)
  Encoder encoder_{1, 191};
  StateEstimate<S> estimate_{};
  double estimate_rx_s_ = -1.0;        // HAL time of the last accepted ODOMETRY
  double valid_estimate_rx_s_ = -1.0;  // ... of the last one that was valid
  PoiMeasurement<S> poi_{};
  double poi_rx_s_ = -1.0;
  double stamp_epoch_s_ = 0.0;
  double last_heartbeat_s_ = -1e300;
  UdpLinkCounters counters_{};
  Px4VehicleMode vehicle_mode_{};
  double vehicle_mode_rx_s_ = -1.0;
  double gcs_rx_s_ = -1.0;
  sockaddr_in gcs_{};
  bool have_gcs_ = false;
  OperatorRequest<S> requests_[kRequestQueue]{};
  int request_head_ = 0, request_count_ = 0;
  std::uint16_t status_text_id_ = 0;
  hal::ParamRequest param_requests_[kParamQueue]{};
  int param_head_ = 0, param_count_ = 0;
  bool queueParamRequest(const hal::ParamRequest& r);
};

extern template class UdpBoardIo<float>;
extern template class UdpBoardIo<double>;

}  // namespace mavlink
}  // namespace pampc
