// UDP board I/O on 127.0.0.1 with a manual clock: estimate in, setpoints and heartbeats out
// only from sendCommand(), timeouts, and no heap in the loop's calls.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "hal/linux/mavlink/udp_board_io.hpp"
#include "tests/mavlink/udp_test_peer.hpp"
#include "tests/support/allocation_counter.hpp"

namespace pampc {
namespace mavlink {
namespace {

Odometry hoverOdometry() {
  StateEstimate<double> est;
  est.valid = true;
  est.x << 1, 2, 3, 1, 0, 0, 0, 0, 0, 0;
  return estimateToOdometry(est, 5);
}

UdpLinkParams<double> loopbackParams() {
  UdpLinkParams<double> p;
  p.bind_address = "127.0.0.1";
  p.bind_port = 0;  // any free port
  p.thrust_map.hover_thrust_normalised = 0.5;
  return p;
}


TEST(UdpBoardIo, DeliversOdometryAsAnEnuEstimateStampedOnTheHalClock) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  EXPECT_FALSE(io.latestEstimate().valid);  // nothing yet
  Peer peer;
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  const StateEstimate<double> est = io.latestEstimate();
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.x[0], 1.0, 1e-6);
  EXPECT_NEAR(est.x[2], 3.0, 1e-6);
  EXPECT_DOUBLE_EQ(est.stamp_s, clock.now_s());
  EXPECT_EQ(io.counters().odometry_in, 1u);
}

TEST(UdpBoardIo, StampsFollowTheAppTimeEpochAndAStoredStampMovesWithIt) {
  ManualClock clock;
  clock.t_ns = 172800LL * 1000000000LL;  // 48 h of uptime
  UdpBoardIo<float> io(clock);
  UdpLinkParams<float> p;
  p.bind_address = "127.0.0.1";
  p.bind_port = 0;
  ASSERT_EQ(io.open(p), Status::kOk);
  io.setStampEpoch(172800.0 - 1.0);  // the app's epoch 1 s ago
  Peer peer;
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  StateEstimate<float> est = io.latestEstimate();
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.stamp_s, 1.0f) << "app time, not float(172800)";
  io.setStampEpoch(172800.0);  // re-based to now: the stored stamp moves with it
  est = io.latestEstimate();
  EXPECT_EQ(est.stamp_s, 0.0f);
}

TEST(UdpBoardIo, SendsSetpointsOnlyWhenTheLoopCommandsAndHeartbeatsAtOneHertz) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer peer;
  RateCommand<double> cmd;
  cmd.source = CommandSource::kPampc;
  cmd.thrust_m_s2 = 9.81;
  cmd.bodyrate_rad_s << 0.1, 0.2, 0.3;
  for (int k = 0; k < 200; ++k) {  // 2 s of a 100 Hz loop, estimate streaming at 100 Hz
    peer.send(hoverOdometry(), io.boundPort());
    settle();
    (void)io.latestEstimate();
    ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
    clock.advance(0.01);
  }
  settle();
  auto frames = peer.drain();
  EXPECT_EQ(Peer::count(frames, 82), 200);
  EXPECT_GE(Peer::count(frames, 0), 2);
  EXPECT_LE(Peer::count(frames, 0), 3);
  SetAttitudeTarget sp;
  for (const Frame& f : frames) {
    if (decode(f, sp)) break;
  }
  EXPECT_EQ(sp.type_mask, 128);
  EXPECT_NEAR(sp.thrust, 0.5f, 1e-6f);
  EXPECT_NEAR(sp.body_pitch_rate, -0.2f, 1e-6f);

  // The loop stops calling sendCommand (a hung solver): nothing more goes out, whatever the
  // estimator does.
  for (int k = 0; k < 150; ++k) {
    peer.send(hoverOdometry(), io.boundPort());
    (void)io.latestEstimate();
    clock.advance(0.01);
  }
  settle();
  EXPECT_TRUE(peer.drain().empty());
}

TEST(UdpBoardIo, EstimateTimesOutThenCommandsStopAndResumeWithTheEstimate) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  p.estimate_timeout_s = 0.1;
  p.command_timeout_s = 0.5;
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer peer;
  RateCommand<double> cmd;
  cmd.source = CommandSource::kPampc;
  cmd.thrust_m_s2 = 9.81;
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  ASSERT_TRUE(io.latestEstimate().valid);
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_TRUE(io.commanding());

  clock.advance(0.15);  // estimate stale
  EXPECT_FALSE(io.latestEstimate().valid);
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);  // the app's fallback command still goes out
  EXPECT_EQ(io.counters().setpoints_out, 2u);

  clock.advance(0.4);  // 0.55 s without an estimate: stop commanding
  EXPECT_FALSE(io.commanding());
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_EQ(io.counters().setpoints_out, 2u);
  EXPECT_EQ(io.counters().commands_withheld, 1u);

  peer.send(hoverOdometry(), io.boundPort());  // estimator back
  settle();
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_TRUE(io.commanding());
  EXPECT_EQ(io.counters().setpoints_out, 3u);
}

// The heartbeat's state (issue 13): STANDBY before any estimate (it said CRITICAL), ACTIVE while
// commanding, CRITICAL once the estimate it commanded with is lost.
TEST(UdpBoardIo, HeartbeatSaysStandbyBeforeAnEstimateActiveWhileCommandingCriticalAfterLoss) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  p.command_timeout_s = 0.5;
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer peer;
  RateCommand<double> cmd;
  cmd.source = CommandSource::kPampc;
  cmd.thrust_m_s2 = 9.81;
  const auto heartbeatState = [&]() {
    settle();
    int state = -1;
    for (const Frame& f : peer.drain()) {
      Heartbeat hb;
      if (decode(f, hb)) state = hb.system_status;
    }
    return state;
  };
  peer.send(Heartbeat(), io.boundPort());  // PX4's heartbeat: the board learns where to send
  settle();
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_EQ(heartbeatState(), 3);  // MAV_STATE_STANDBY
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  (void)io.latestEstimate();
  clock.advance(1.0);
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_EQ(heartbeatState(), 4);  // MAV_STATE_ACTIVE
  clock.advance(1.0);              // no estimate for 1 s: beyond command_timeout_s
  ASSERT_EQ(io.sendCommand(cmd), Status::kOk);
  EXPECT_EQ(heartbeatState(), 5);  // MAV_STATE_CRITICAL
  EXPECT_EQ(companionState(false, false), 3);
  EXPECT_EQ(companionState(true, false), 5);
  EXPECT_EQ(companionState(true, true), 4);
}

TEST(UdpBoardIo, IdleCommandsOfAnUninitialisedControllerAreNotStreamed) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer peer;
  RateCommand<double> idle;  // source kIdle by default
  idle.thrust_m_s2 = 2.0;
  RateCommand<double> pampc = idle;
  pampc.source = CommandSource::kPampc;
  peer.send(hoverOdometry(), io.boundPort());
  settle();
  ASSERT_TRUE(io.latestEstimate().valid);
  ASSERT_EQ(io.sendCommand(idle), Status::kOk);
  ASSERT_EQ(io.sendCommand(pampc), Status::kOk);
  settle();
  const auto frames = peer.drain();
  EXPECT_EQ(Peer::count(frames, 82), 1);
  EXPECT_EQ(io.counters().idle_withheld, 1u);
  EXPECT_EQ(io.counters().setpoints_out, 1u);
}

TEST(UdpBoardIo, AnEstimatorReportingFailureIsInvalidAndIsNotCommandedOn) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer peer;
  Odometry failed = hoverOdometry();
  failed.quality = -1;
  for (int k = 0; k < 60; ++k) {
    peer.send(failed, io.boundPort());
    settle();
    EXPECT_FALSE(io.latestEstimate().valid);
    clock.advance(0.01);
  }
  EXPECT_FALSE(io.commanding());
}

TEST(UdpBoardIo, PoiArrivesConvertedAndTimesOut) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer peer;
  PoiMeasurement<double> poi;
  poi.position_w << 3, 0, 0.5;
  poi.tracked_features = 12;
  poi.valid = true;
  peer.send(measurementToPoi(poi, 1), io.boundPort());
  settle();
  PoiMeasurement<double> got = io.latestPoi();
  ASSERT_TRUE(got.valid);
  EXPECT_NEAR(got.position_w[0], 3.0, 1e-6);
  EXPECT_NEAR(got.position_w[2], 0.5, 1e-6);
  EXPECT_EQ(got.tracked_features, 12);
  clock.advance(0.2);
  EXPECT_FALSE(io.latestPoi().valid);
}

TEST(UdpBoardIo, LoopCallsAllocateNothing) {
  ManualClock clock;
  UdpBoardIo<float> io(clock);
  UdpLinkParams<float> p;
  p.bind_address = "127.0.0.1";
  p.bind_port = 0;
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer peer;
  RateCommand<float> cmd;
  cmd.source = CommandSource::kPampc;
  cmd.thrust_m_s2 = 9.81f;
  const Odometry odo = hoverOdometry();
  for (int k = 0; k < 20; ++k) peer.send(odo, io.boundPort());
  settle();
  test::AllocationScope scope;
  for (int k = 0; k < 20; ++k) {
    (void)io.latestEstimate();
    (void)io.latestPoi();
    (void)io.sendCommand(cmd);
    clock.advance(0.01);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(io.counters().setpoints_out, 0u);
}

Odometry odometryAt(float x_ned, float y_ned, float z_ned) {
  Odometry m = hoverOdometry();
  m.x = x_ned;
  m.y = y_ned;
  m.z = z_ned;
  return m;
}

RateCommand<double> pampcCommand() {
  RateCommand<double> cmd;
  cmd.source = CommandSource::kPampc;
  cmd.thrust_m_s2 = 9.81;
  return cmd;
}

// Issue 15: 100 ODOMETRY frames of system 42 placed 100 m away used to be accepted.
TEST(UdpBoardIo, FramesOfAnotherSystemAreDroppedAndCounted) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer intruder(42, 1);
  for (int k = 0; k < 100; ++k) intruder.send(odometryAt(100.0f, 0.0f, -1.0f), io.boundPort());
  settle();
  EXPECT_FALSE(io.latestEstimate().valid);
  (void)io.latestEstimate();  // more than one poll's worth: drain it all
  EXPECT_EQ(io.counters().frames_wrong_system, 100u);
  EXPECT_EQ(io.counters().odometry_in, 0u);
  Peer px4;
  px4.send(hoverOdometry(), io.boundPort());
  intruder.send(odometryAt(100.0f, 0.0f, -1.0f), io.boundPort());  // right after the genuine one
  settle();
  const StateEstimate<double> est = io.latestEstimate();
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.x[0], 1.0, 1e-6);  // the genuine estimate, not the forged one behind it
  EXPECT_EQ(io.counters().frames_wrong_system, 101u);

  // a bench set-up may take any system, and says so
  UdpLinkParams<double> bench = loopbackParams();
  bench.accept_any_system = true;
  UdpBoardIo<double> open_io(clock);
  ASSERT_EQ(open_io.open(bench), Status::kOk);
  intruder.send(odometryAt(100.0f, 0.0f, -1.0f), open_io.boundPort());
  settle();
  EXPECT_NEAR(open_io.latestEstimate().x[1], 100.0, 1e-4);  // NED x is ENU y
}

// Issue 15: a ground station's heartbeats from another port diverted the setpoints, and a VIO on
// another port than PX4 left PX4 with 1 Hz of setpoints.
TEST(UdpBoardIo, SetpointsGoToTheFlightControllerAndToNoOtherSender) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer px4(1, 1), vio(1, 197), ground(255, 190);
  px4.send(Heartbeat{}, io.boundPort());
  for (int k = 0; k < 10; ++k) {
    vio.send(hoverOdometry(), io.boundPort());  // the estimate comes from the VIO's port
    ground.send(Heartbeat{}, io.boundPort());
    settle();
    EXPECT_EQ(io.sendCommand(pampcCommand()), Status::kOk);
    clock.advance(0.01);
  }
  settle();
  EXPECT_EQ(Peer::count(px4.drain(), 82), 10);
  EXPECT_EQ(Peer::count(vio.drain(), 82), 0);
  EXPECT_EQ(Peer::count(ground.drain(), 82), 0);
  EXPECT_EQ(io.counters().frames_wrong_system, 10u);
}

TEST(UdpBoardIo, EstimatesAndPointsOnlyFromTheirConfiguredComponents) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  p.estimate_compid = 197;  // MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
  p.poi_compid = 100;       // MAV_COMP_ID_CAMERA
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer px4(1, 1), vio(1, 197), camera(1, 100);
  px4.send(odometryAt(50.0f, 0.0f, -1.0f), io.boundPort());
  settle();
  EXPECT_FALSE(io.latestEstimate().valid);
  EXPECT_EQ(io.counters().frames_wrong_component, 1u);
  vio.send(hoverOdometry(), io.boundPort());
  PampcPoi poi;
  poi.flags = kPoiFlagValid;
  poi.x = 2.0f;
  px4.send(poi, io.boundPort());
  settle();
  EXPECT_TRUE(io.latestEstimate().valid);
  EXPECT_FALSE(io.latestPoi().valid);  // from PX4, not the camera
  EXPECT_EQ(io.counters().frames_wrong_component, 2u);
  camera.send(poi, io.boundPort());
  settle();
  EXPECT_TRUE(io.latestPoi().valid);
}

TEST(UdpBoardIo, DatagramsFromAnotherHostThanTheConfiguredOneAreDropped) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  p.accept_address = "127.0.0.2";  // the peers below send from 127.0.0.1
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer px4;
  px4.send(hoverOdometry(), io.boundPort());
  settle();
  EXPECT_FALSE(io.latestEstimate().valid);
  EXPECT_EQ(io.counters().datagrams_wrong_address, 1u);
  p.accept_address = "127.0.0.1";
  ASSERT_EQ(io.open(p), Status::kOk);
  px4.send(hoverOdometry(), io.boundPort());
  settle();
  EXPECT_TRUE(io.latestEstimate().valid);
  p.accept_address = "not-an-address";
  EXPECT_EQ(io.open(p), Status::kInvalidArgument);
}

// PX4 accepts LOCAL_FRD for external vision (a VIO without a compass); it used to be refused.
TEST(UdpBoardIo, LocalFrdOdometryIsConvertedAsNedAndItsResetCounterPassedOn) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(loopbackParams()), Status::kOk);
  Peer px4;
  Odometry odo = odometryAt(1.0f, 2.0f, -3.0f);
  odo.frame_id = kMavFrameLocalFrd;
  odo.reset_counter = 7;
  px4.send(odo, io.boundPort());
  settle();
  const StateEstimate<double> est = io.latestEstimate();
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.x[0], 2.0, 1e-6);  // forward-right-down -> its FLU twin, as NED -> ENU
  EXPECT_NEAR(est.x[1], 1.0, 1e-6);
  EXPECT_NEAR(est.x[2], 3.0, 1e-6);
  EXPECT_EQ(est.reset_counter, 7);
  odo.frame_id = 8;  // MAV_FRAME_BODY_NED: not a frame we convert
  px4.send(odo, io.boundPort());
  settle();
  (void)io.latestEstimate();
  EXPECT_EQ(io.counters().odometry_rejected, 1u);
}

// A flood of garbage, truncated frames and forged systems between genuine estimates: every
// tick's estimate is the genuine one, no poll does more than its bounded work, and the setpoint
// stream to PX4 does not change.
TEST(UdpBoardIo, AFloodOfGarbageTruncatedAndForgedFramesLeavesTheGenuineEstimate) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  ASSERT_EQ(io.open(p), Status::kOk);
  Peer px4, intruder(42, 1), noise(1, 1);
  std::uint32_t rng = 12345;
  auto next = [&rng]() {
    rng = rng * 1664525u + 1013904223u;
    return rng >> 24;
  };
  int ticks_ok = 0;
  for (int tick = 0; tick < 50; ++tick) {
    px4.send(hoverOdometry(), io.boundPort());
    for (int k = 0; k < 10; ++k) {
      std::uint8_t buf[kMaxFrameLength];
      switch (k % 3) {
        case 0: {  // random bytes, some starting with the STX
          const std::size_t n = 1 + next() % 200;
          for (std::size_t i = 0; i < n; ++i) buf[i] = static_cast<std::uint8_t>(next());
          if (k % 2 == 0) buf[0] = kStxV2;
          noise.sendRaw(buf, n, io.boundPort());
          break;
        }
        case 1: {  // a genuine-looking frame cut short
          const std::size_t n = noise.encode(odometryAt(100.0f, 0.0f, -1.0f), buf);
          noise.sendRaw(buf, 1 + next() % (n - 1), io.boundPort());
          break;
        }
        default:  // a valid frame of another system
          intruder.send(odometryAt(100.0f, 0.0f, -1.0f), io.boundPort());
      }
    }
    settle();
    const std::uint32_t before = io.counters().datagrams_in;
    const StateEstimate<double> est = io.latestEstimate();
    EXPECT_LE(io.counters().datagrams_in - before, std::uint32_t(p.max_datagrams_per_poll));
    if (est.valid && std::fabs(est.x[0] - 1.0) < 1e-6 && std::fabs(est.x[1] - 2.0) < 1e-6) ++ticks_ok;
    EXPECT_EQ(io.sendCommand(pampcCommand()), Status::kOk);
    clock.advance(0.01);
  }
  EXPECT_EQ(ticks_ok, 50);
  settle();
  EXPECT_EQ(Peer::count(px4.drain(), 82), 50);
  EXPECT_EQ(Peer::count(intruder.drain(), 82), 0);
  EXPECT_GT(io.counters().frames_wrong_system, 0u);
  EXPECT_EQ(io.counters().odometry_in, 50u);  // the genuine ones, nothing else
}

TEST(UdpBoardIo, RefusesBadParameters) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  UdpLinkParams<double> p = loopbackParams();
  p.bind_address = "not-an-address";
  EXPECT_EQ(io.open(p), Status::kInvalidArgument);
  p = loopbackParams();
  p.thrust_map.hover_thrust_normalised = 0.0;
  EXPECT_EQ(io.open(p), Status::kInvalidArgument);
  p = loopbackParams();
  p.command_timeout_s = 0.0;
  EXPECT_EQ(io.open(p), Status::kInvalidArgument);
  p = loopbackParams();
  p.gcs_system = p.target_system;  // the ground station cannot be the vehicle
  EXPECT_EQ(io.open(p), Status::kInvalidArgument);
  EXPECT_FALSE(io.isOpen());
  EXPECT_EQ(io.sendCommand(RateCommand<double>{}), Status::kNotInitialised);
}

// ---- the operator's link (issue 13) --------------------------------------------------------

UdpLinkParams<double> operatorParams() {
  UdpLinkParams<double> p = loopbackParams();
  p.gcs_system = 255;
  return p;
}

CommandLong commandForUs(std::uint16_t command) {
  CommandLong c;
  c.command = command;
  c.target_system = 1;
  c.target_component = 191;
  return c;
}

std::vector<std::string> statusTexts(const std::vector<Frame>& frames) {
  std::vector<std::string> texts;
  for (const Frame& f : frames) {
    StatusText t;
    if (decode(f, t)) texts.emplace_back(t.text, statusTextLength(t));
  }
  return texts;
}

TEST(UdpBoardIoOperator, Px4sHeartbeatGivesItsModeUntilItGoesStale) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  EXPECT_FALSE(io.vehicleMode().known);
  Peer px4;
  px4.send(px4Heartbeat(true, false), io.boundPort());
  settle();
  io.poll();
  VehicleModeReport m = io.vehicleMode();
  EXPECT_TRUE(m.known && m.armed && !m.offboard);
  px4.send(px4Heartbeat(true, true), io.boundPort());
  settle();
  io.poll();
  m = io.vehicleMode();
  EXPECT_TRUE(m.known && m.armed && m.offboard);
  // a heartbeat of another component of the vehicle (a camera) is not PX4's mode
  Peer camera(1, 100);
  camera.send(px4Heartbeat(false, false), io.boundPort());
  settle();
  io.poll();
  EXPECT_TRUE(io.vehicleMode().offboard);
  clock.advance(3.01);  // vehicle_mode_timeout_s
  m = io.vehicleMode();
  EXPECT_FALSE(m.known);
  EXPECT_FALSE(m.armed || m.offboard) << "a stale report is not armed / offboard";
  EXPECT_EQ(io.counters().vehicle_heartbeats_in, 2u);
}

TEST(UdpBoardIoOperator, CommandsAndGoalsOfTheGroundStationBecomeRequestsAndAreAnswered) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  Peer px4;  // so that STATUSTEXT has a flight controller to go to
  px4.send(px4Heartbeat(true, true), io.boundPort());
  Peer gcs(255, 190);
  gcs.send(Heartbeat{}, io.boundPort());
  gcs.send(commandForUs(kMavCmdNavTakeoff), io.boundPort());
  HoverGoal<double> goal;
  goal.position_enu_m = Vec3<double>(2, 1, 1.5);  // east 2, north 1, up 1.5
  goal.yaw_enu_rad = 0.5;
  goal.hold_heading = true;
  SetPositionTargetLocalNed target;
  ASSERT_EQ(hoverGoalToPositionTarget(goal, 0, 1, 191, target), Status::kOk);
  gcs.send(target, io.boundPort());
  gcs.send(commandForUs(kMavCmdNavLand), io.boundPort());
  gcs.send(commandForUs(400), io.boundPort());  // MAV_CMD_COMPONENT_ARM_DISARM: not ours
  CommandLong other = commandForUs(kMavCmdNavLand);
  other.target_component = 1;  // for PX4, not for us
  gcs.send(other, io.boundPort());
  settle();

  OperatorRequest<double> r;
  ASSERT_TRUE(io.nextRequest(r));
  EXPECT_EQ(r.kind, OperatorRequestKind::kTakeoff);
  EXPECT_EQ(r.link_command, kMavCmdNavTakeoff);
  io.answerRequest(r, Status::kOk, "accepted");
  ASSERT_TRUE(io.nextRequest(r));
  EXPECT_EQ(r.kind, OperatorRequestKind::kGoal);
  EXPECT_NEAR((r.position_m - goal.position_enu_m).norm(), 0, 1e-6);
  EXPECT_TRUE(r.use_yaw);
  EXPECT_NEAR(r.yaw_rad, 0.5, 1e-6);
  io.answerRequest(r, Status::kInvalidArgument, "goal refused: farther from the vehicle than goal_max_distance_m");
  ASSERT_TRUE(io.nextRequest(r));
  EXPECT_EQ(r.kind, OperatorRequestKind::kLand);
  io.answerRequest(r, Status::kInvalidArgument, "refused: not engaged");
  EXPECT_FALSE(io.nextRequest(r));
  EXPECT_EQ(io.counters().gcs_frames_not_for_us, 1u);
  EXPECT_EQ(io.counters().requests_rejected, 1u);  // the unsupported command

  settle();
  const std::vector<Frame> back = gcs.drain();
  std::vector<CommandAck> acks;
  for (const Frame& f : back) {
    CommandAck a;
    if (decode(f, a)) acks.push_back(a);
  }
  ASSERT_EQ(acks.size(), 3u);
  EXPECT_EQ(acks[0].command, 400);  // answered at once
  EXPECT_EQ(acks[0].result, kMavResultUnsupported);
  EXPECT_EQ(acks[1].command, kMavCmdNavTakeoff);
  EXPECT_EQ(acks[1].result, kMavResultAccepted);
  EXPECT_EQ(acks[2].command, kMavCmdNavLand);
  EXPECT_EQ(acks[2].result, kMavResultDenied);
  const std::vector<std::string> texts = statusTexts(back);
  ASSERT_EQ(texts.size(), 3u);  // the goal's refusal in two chunks, the landing's in one
  EXPECT_EQ(texts[0] + texts[1], "pampc: goal refused: farther from the vehicle than goal_max_distance_m");
  EXPECT_EQ(texts[2], "pampc: refused: not engaged");
  EXPECT_EQ(statusTexts(px4.drain()).size(), 3u) << "PX4 gets them too, to forward";
}

TEST(UdpBoardIoOperator, ModeChangesGoOutAsStatusTextAndTheGroundLinkIsWatched) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  EXPECT_FALSE(io.vehicleMode().ground_link_alive) << "no ground station heard yet";
  Peer gcs(255, 190);
  gcs.send(Heartbeat{}, io.boundPort());
  settle();
  io.poll();
  EXPECT_TRUE(io.vehicleMode().ground_link_alive);
  io.announceMode(OperatorMode::kHold, OperatorMode::kLost, "estimate lost");
  settle();
  std::vector<Frame> back = gcs.drain();
  ASSERT_EQ(back.size(), 1u);
  StatusText t;
  ASSERT_TRUE(decode(back[0], t));
  EXPECT_EQ(std::string(t.text, statusTextLength(t)), "pampc: hold -> lost: estimate lost");
  EXPECT_EQ(t.severity, kMavSeverityCritical);
  EXPECT_EQ(t.id, 0);
  clock.advance(3.01);
  EXPECT_FALSE(io.vehicleMode().ground_link_alive);
  // without a ground station configured its frames are dropped as before, and the link is alive
  UdpBoardIo<double> plain(clock);
  ASSERT_EQ(plain.open(loopbackParams()), Status::kOk);
  EXPECT_TRUE(plain.vehicleMode().ground_link_alive);
  gcs.send(commandForUs(kMavCmdNavTakeoff), plain.boundPort());
  settle();
  OperatorRequest<double> r;
  EXPECT_FALSE(plain.nextRequest(r));
  EXPECT_EQ(plain.counters().frames_wrong_system, 1u);
}

TEST(UdpBoardIoOperator, AFullQueueRefusesTemporarilyAndABadGoalIsRefusedAtTheEdge) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  Peer gcs(255, 190);
  for (int i = 0; i < UdpBoardIo<double>::kRequestQueue + 2; ++i) gcs.send(commandForUs(kMavCmdNavLand), io.boundPort());
  SetPositionTargetLocalNed velocity;  // a velocity setpoint: not flown
  velocity.target_system = 1;
  velocity.target_component = 191;
  velocity.type_mask = 0x0DC7;  // position ignored, velocity used
  gcs.send(velocity, io.boundPort());
  settle();
  io.poll();
  EXPECT_EQ(io.counters().requests_in, static_cast<std::uint32_t>(UdpBoardIo<double>::kRequestQueue));
  EXPECT_EQ(io.counters().requests_rejected, 3u);
  settle();
  const std::vector<Frame> back = gcs.drain();
  int temporarily = 0;
  for (const Frame& f : back) {
    CommandAck a;
    if (decode(f, a) && a.result == kMavResultTemporarilyRejected) ++temporarily;
  }
  EXPECT_EQ(temporarily, 2);
  const std::vector<std::string> texts = statusTexts(back);
  ASSERT_EQ(texts.size(), 2u);
  EXPECT_EQ(texts[0] + texts[1], "pampc: goal refused: only LOCAL_NED position (+ yaw) setpoints are flown");
}

TEST(UdpBoardIoOperator, TrajectoriesOfTheGroundStationBecomeCircleAndWaypointRequestsInEnu) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  Peer gcs(255, 190);
  PampcTrajectory circle;
  circle.kind = kTrajectoryKindCircle;
  circle.x[0] = 1.0f;   // north
  circle.y[0] = 2.0f;   // east
  circle.z[0] = -1.5f;  // 1.5 m up
  circle.radius = 1.2f;
  circle.laps = 2.0f;
  circle.speed = 1.5f;
  circle.yaw_mode = 1;
  gcs.send(circle, io.boundPort());
  PampcTrajectory wp;
  wp.kind = kTrajectoryKindWaypoints;
  wp.count = 2;
  wp.x[0] = 3.0f;
  wp.y[0] = 4.0f;
  wp.z[0] = -2.0f;
  wp.heading[0] = 0.0f;  // north: ENU yaw +90 deg
  wp.x[1] = 5.0f;
  wp.heading[1] = NAN;   // keep
  wp.speed = 0.8f;
  gcs.send(wp, io.boundPort());
  PampcTrajectory bad = wp;
  bad.kind = 7;
  gcs.send(bad, io.boundPort());
  settle();
  OperatorRequest<double> r;
  ASSERT_TRUE(io.nextRequest(r));
  EXPECT_EQ(r.kind, OperatorRequestKind::kCircle);
  EXPECT_NEAR((r.position_m - Vec3<double>(2, 1, 1.5)).norm(), 0, 1e-6);
  EXPECT_NEAR(r.radius_m, 1.2, 1e-6);
  EXPECT_NEAR(r.laps, 2.0, 1e-6);
  EXPECT_NEAR(r.speed_m_s, 1.5, 1e-6);
  EXPECT_EQ(r.heading, CircleHeading::kAlongPath);
  ASSERT_TRUE(io.nextRequest(r));
  EXPECT_EQ(r.kind, OperatorRequestKind::kWaypoints);
  ASSERT_EQ(r.waypoint_count, 2);
  EXPECT_NEAR((r.waypoint_m[0] - Vec3<double>(4, 3, 2)).norm(), 0, 1e-6);
  EXPECT_TRUE(r.waypoint_use_yaw[0]);
  EXPECT_NEAR(r.waypoint_yaw_rad[0], M_PI / 2, 1e-6);
  EXPECT_NEAR((r.waypoint_m[1] - Vec3<double>(0, 5, 0)).norm(), 0, 1e-6);
  EXPECT_FALSE(r.waypoint_use_yaw[1]);
  EXPECT_FALSE(io.nextRequest(r)) << "kind 7 is refused at the edge";
  EXPECT_EQ(io.counters().requests_rejected, 1u);
}

TEST(UdpBoardIoOperator, ParameterRequestsOfTheGroundStationAreQueuedAndAnsweredAsParamValue) {
  ManualClock clock;
  UdpBoardIo<double> io(clock);
  ASSERT_EQ(io.open(operatorParams()), Status::kOk);
  Peer gcs(255, 190);
  ParamRequestList list;
  list.target_system = 1;
  list.target_component = 0;  // every component
  gcs.send(list, io.boundPort());
  ParamRequestRead read;
  read.target_component = 191;
  (void)setParamId(read.param_id, "vel_slack_weight");  // 16 characters, no NUL on the wire
  gcs.send(read, io.boundPort());
  ParamSet set;
  set.target_component = 191;
  (void)setParamId(set.param_id, "Q_perception");
  set.param_value = 12.5f;
  gcs.send(set, io.boundPort());
  ParamSet as_int = set;
  as_int.param_type = kMavParamTypeInt32;
  gcs.send(as_int, io.boundPort());
  ParamSet for_px4 = set;
  for_px4.target_component = 1;
  gcs.send(for_px4, io.boundPort());
  settle();
  hal::ParamRequest r;
  ASSERT_TRUE(io.nextParamRequest(r));
  EXPECT_EQ(r.kind, hal::ParamRequestKind::kList);
  ASSERT_TRUE(io.nextParamRequest(r));
  EXPECT_EQ(r.kind, hal::ParamRequestKind::kRead);
  EXPECT_STREQ(r.id, "vel_slack_weight");
  EXPECT_EQ(r.index, -1);
  ASSERT_TRUE(io.nextParamRequest(r));
  EXPECT_EQ(r.kind, hal::ParamRequestKind::kSet);
  EXPECT_STREQ(r.id, "Q_perception");
  EXPECT_EQ(r.value, 12.5);
  EXPECT_FALSE(io.nextParamRequest(r)) << "the INT32 set and the one for PX4 are not queued";
  EXPECT_EQ(io.counters().param_requests_dropped, 1u);
  EXPECT_EQ(io.counters().gcs_frames_not_for_us, 1u);
  io.sendParamValue("Q_perception", 12.5, 4, 62);
  settle();
  const std::vector<Frame> back = gcs.drain();
  int values = 0;
  for (const Frame& f : back) {
    ParamValue v;
    if (!decode(f, v)) continue;
    ++values;
    EXPECT_TRUE(paramIdEquals(v.param_id, "Q_perception"));
    EXPECT_EQ(v.param_value, 12.5f);
    EXPECT_EQ(v.param_index, 4);
    EXPECT_EQ(v.param_count, 62);
    EXPECT_EQ(v.param_type, kMavParamTypeReal32);
  }
  EXPECT_EQ(values, 1);
  const std::vector<std::string> texts = statusTexts(back);
  ASSERT_EQ(texts.size(), 2u);  // the INT32 set's refusal, 2 chunks
  EXPECT_EQ(texts[0] + texts[1], "pampc: parameter Q_perception refused: parameters are REAL32 (switches and counts as 0.0, 1.0, ...)");
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
