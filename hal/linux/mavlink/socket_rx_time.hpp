// When a datagram arrived, not when the loop got round to reading it: the board reads its socket
// only from the control loop (up to one 10 ms tick later), which would add up to a tick to a
// TIMESYNC round trip and half of it to the offset. The kernel stamps each datagram on arrival
// (SO_TIMESTAMPNS); that stamp is CLOCK_REALTIME, so what we take from it is the delay since
// arrival (realtime now minus realtime at arrival), subtracted from the HAL clock's now.
// A realtime clock stepped in between (NTP) gives a delay < 0 or absurd: reported as unknown.
#pragma once

#include <cstddef>
#include <cstdint>

#include <netinet/in.h>
#include <sys/types.h>

namespace pampc {
namespace mavlink {

// Asks the kernel to stamp arriving datagrams. False when it cannot (the delay is then unknown).
bool enableRxTimestamps(int fd);

// recvfrom() that also returns how long ago the datagram arrived (ns, >= 0), or -1 when unknown.
ssize_t receiveWithDelay(int fd, std::uint8_t* buf, std::size_t capacity, sockaddr_in& from,
                         std::int64_t& delay_ns);

}  // namespace mavlink
}  // namespace pampc
