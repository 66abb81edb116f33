#include "hal/linux/mavlink/socket_rx_time.hpp"

#include <sys/socket.h>
#include <time.h>

#include <cstring>

namespace pampc {
namespace mavlink {

namespace {
constexpr std::int64_t kMaxPlausibleDelayNs = 1'000'000'000;  // a datagram waits < 1 s in a 100 Hz loop

std::int64_t toNs(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}
}  // namespace

bool enableRxTimestamps(int fd) {
  const int on = 1;
  return ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

ssize_t receiveWithDelay(int fd, std::uint8_t* buf, std::size_t capacity, sockaddr_in& from,
                         std::int64_t& delay_ns) {
  delay_ns = -1;
  iovec iov{buf, capacity};
  alignas(cmsghdr) std::uint8_t control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd, &msg, 0);
  if (n < 0) return n;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    if (c->cmsg_len < CMSG_LEN(sizeof(timespec))) continue;  // a short control message: no stamp
    timespec arrived{};
    std::memcpy(&arrived, CMSG_DATA(c), sizeof arrived);
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    const std::int64_t d = toNs(now) - toNs(arrived);
    if (d >= 0 && d <= kMaxPlausibleDelayNs) delay_ns = d;
  }
  return n;
}

}  // namespace mavlink
}  // namespace pampc
