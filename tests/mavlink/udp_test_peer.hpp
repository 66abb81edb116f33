// Test doubles of the UDP link tests: a manual HAL clock and the other end of the link (a plain
// UDP socket speaking our codec).
#pragma once

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

#include "hal/interfaces/clock.hpp"
#include "hal/linux/mavlink/frame.hpp"

namespace pampc {
namespace mavlink {

class ManualClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override { return t_ns; }
  void advance(double s) { t_ns += static_cast<std::int64_t>(s * 1e9); }
  std::int64_t t_ns = 1000000000;
};

// The estimator / flight controller side: a plain UDP socket speaking our codec, by default as
// PX4 itself (system 1, component 1).
class Peer {
 public:
  explicit Peer(std::uint8_t sysid = 1, std::uint8_t compid = 1) : enc_(sysid, compid) {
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
    sendRaw(buf, n, port);
  }
  void sendRaw(const std::uint8_t* data, std::size_t n, std::uint16_t port) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ASSERT_EQ(::sendto(fd_, data, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to), ssize_t(n));
  }
  template <class Msg>
  std::size_t encode(const Msg& m, std::uint8_t* buf) {
    return enc_.encode(m, buf, kMaxFrameLength);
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
  Encoder enc_;
  Parser parser_;
};

inline void settle() { ::usleep(2000); }  // loopback delivery

}  // namespace mavlink
}  // namespace pampc
