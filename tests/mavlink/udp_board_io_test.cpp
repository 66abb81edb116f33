// UDP board I/O on 127.0.0.1 with a manual clock: estimate in, setpoints and heartbeats out
// only from sendCommand(), timeouts, and no heap in the loop's calls.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <vector>

#include "hal/linux/mavlink/udp_board_io.hpp"
#include "tests/support/allocation_counter.hpp"

namespace pampc {
namespace mavlink {
namespace {

class ManualClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override { return t_ns; }
  void advance(double s) { t_ns += static_cast<std::int64_t>(s * 1e9); }
  std::int64_t t_ns = 1000000000;
};

// The estimator / flight controller side: a plain UDP socket speaking our codec.
class Peer {
 public:
  Peer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Peer() { ::close(fd_); }
  template <class Msg>
  void send(const Msg& m, std::uint16_t port) {
    std::uint8_t buf[kMaxFrameLength];
    const std::size_t n = enc_.encode(m, buf, sizeof buf);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ASSERT_EQ(::sendto(fd_, buf, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to), ssize_t(n));
  }
  // Everything received so far.
  std::vector<Frame> drain() {
    std::vector<Frame> frames;
    std::uint8_t buf[2048];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      parser_.parse(buf, std::size_t(n), [&](const Frame& f) { frames.push_back(f); });
    }
    return frames;
  }
  static int count(const std::vector<Frame>& f, std::uint32_t id) {
    int c = 0;
    for (const Frame& x : f) c += x.msgid == id;
    return c;
  }

 private:
  int fd_ = -1;
  Encoder enc_{1, 1};
  Parser parser_;
};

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

void settle() { ::usleep(2000); }  // loopback delivery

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
  EXPECT_FALSE(io.isOpen());
  EXPECT_EQ(io.sendCommand(RateCommand<double>{}), Status::kNotInitialised);
}

}  // namespace
}  // namespace mavlink
}  // namespace pampc
