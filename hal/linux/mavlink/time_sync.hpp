// The offset of a remote clock (the flight controller's) from the board's, estimated with
// MAVLink TIMESYNC (mavlink.io/en/services/timesync.html). Pure: times are arguments (ns of the
// board's HAL clock), no I/O, no allocation; UdpBoardIo sends and receives the messages.
//
//   request : we send tc1 = 0, ts1 = board time t0 (ns)
//   answer  : the remote echoes ts1 and puts its own time tc1 (ns) when it handled the request;
//             it arrives at board time t1. Round trip rtt = t1 - t0; assuming the two legs take
//             equally long, the remote read tc1 at board time (t0 + t1) / 2, so
//                 offset = tc1 - (t0 + t1) / 2          (remote minus board, ns)
//             and a remote time T maps to board time T - offset.
//
// The error of one sample is at most rtt / 2 (all of the delay on one leg) and is usually much
// less; delays only ever add (queues, scheduling), never subtract. So the filter keeps the
// sample with the smallest rtt among the last kWindow accepted ones (NTP's clock filter argues
// the same way), not a mean: a mean would carry every delayed sample's bias. The window is
// short (8 samples, 8 s at 1 Hz) because the two crystals drift apart (20-50 ppm: 0.2-0.4 ms
// over 8 s) and the kept sample ages.
//
// Refused answers: ts1 that is not one of our outstanding requests (someone else's answer, a
// duplicate, or a forgery), rtt above max_rtt_ns (the bound rtt / 2 would be too loose), an
// answer addressed to another system / component. A remote clock that jumps (PX4 rebooted:
// its boot time starts again) gives samples far from the estimate: kJumpSamples of them in a
// row restart the estimate; until then they are counted and not used.
#pragma once

#include <cstdint>

namespace pampc {
namespace mavlink {

struct TimeSyncParams {
  std::int64_t max_rtt_ns = 10'000'000;             // answers slower than 10 ms are refused (PX4 uses 10 ms too)
  std::int64_t fast_period_ns = 100'000'000;        // request period until synced (10 Hz)
  std::int64_t slow_period_ns = 1'000'000'000;      // request period once synced (1 Hz)
  int samples_to_sync = 5;                          // accepted answers before the offset is used
  std::int64_t lost_after_ns = 10'000'000'000;      // no accepted answer for 10 s: not synced
  std::int64_t max_deviation_ns = 100'000'000;      // a sample this far from the estimate: a jump?

  bool valid() const {
    return max_rtt_ns > 0 && fast_period_ns > 0 && slow_period_ns >= fast_period_ns &&
           samples_to_sync >= 1 && samples_to_sync <= 8 /* TimeSync::kWindow */ && lost_after_ns > 0 &&
           max_deviation_ns > 0 && max_rtt_ns / 2 < max_deviation_ns;
  }
};

struct TimeSyncStats {
  std::uint32_t requests_out = 0;
  std::uint32_t answers_accepted = 0;
  std::uint32_t answers_unknown_ts1 = 0;   // not one of our outstanding requests
  std::uint32_t answers_rtt_too_large = 0;
  std::uint32_t answers_not_for_us = 0;    // addressed to another system / component
  std::uint32_t answers_deviating = 0;     // far from the estimate (a clock jump?), not used
  std::uint32_t answers_malformed = 0;     // tc1 < 0, or an offset beyond +-2^62 ns (146 years)
  std::uint32_t resets = 0;                // estimate restarted after a jump of the remote clock
  std::int64_t last_rtt_ns = -1;           // of the last accepted answer
};

// What an answer did.
enum class TimeSyncAnswer : std::uint8_t { kAccepted, kUnknownTs1, kRttTooLarge, kNotForUs, kDeviating, kMalformed };

class TimeSync {
 public:
  static constexpr int kWindow = 8;    // accepted samples the minimum-rtt filter looks at
  static constexpr int kPending = 8;   // outstanding requests remembered (a lost answer ages out)
  static constexpr int kJumpSamples = 3;
  static constexpr std::int64_t kMaxOffsetNs = std::int64_t(1) << 62;  // 146 years

  explicit TimeSync(const TimeSyncParams& params = TimeSyncParams{}) : params_(params) {}

  void reset(const TimeSyncParams& params) { *this = TimeSync(params); }

  // True when a request should go out at board time now_ns (10 Hz until synced, then 1 Hz).
  bool requestDue(std::int64_t now_ns) const {
    if (last_request_ns_ < 0) return true;
    const std::int64_t period = synced(now_ns) ? params_.slow_period_ns : params_.fast_period_ns;
    return now_ns - last_request_ns_ >= period;
  }

  // The ts1 of a request sent at now_ns (remembered until answered or overwritten). ts1 = 0
  // would read as "no request" in our own bookkeeping: a clock at 0 ns asks with 1 ns.
  std::int64_t makeRequest(std::int64_t now_ns) {
    const std::int64_t ts1 = now_ns > 0 ? now_ns : 1;
    pending_[pending_next_] = ts1;
    pending_next_ = (pending_next_ + 1) % kPending;
    last_request_ns_ = now_ns;
    ++stats_.requests_out;
    return ts1;
  }

  // An answer (tc1 != 0) that arrived at board time rx_ns. for_us: its target ids are ours (or
  // both 0: an older remote that does not fill them in; the ts1 match still protects us).
  // A negative tc1 is no clock of a remote we sync to (PX4 counts only tc1 > 0 as an answer):
  // malformed, and refused before any arithmetic on it (the values come off the wire).
  TimeSyncAnswer onAnswer(std::int64_t tc1_ns, std::int64_t ts1_ns, std::int64_t rx_ns, bool for_us) {
    if (!for_us) {
      ++stats_.answers_not_for_us;
      return TimeSyncAnswer::kNotForUs;
    }
    if (tc1_ns < 0) {
      ++stats_.answers_malformed;
      return TimeSyncAnswer::kMalformed;
    }
    int slot = -1;
    for (int i = 0; i < kPending; ++i) {
      if (pending_[i] != 0 && pending_[i] == ts1_ns) slot = i;
    }
    if (slot < 0) {
      ++stats_.answers_unknown_ts1;
      return TimeSyncAnswer::kUnknownTs1;
    }
    pending_[slot] = 0;  // one answer per request: a duplicate is unknown
    const std::int64_t rtt = rx_ns - ts1_ns;
    if (rtt < 0 || rtt > params_.max_rtt_ns) {
      ++stats_.answers_rtt_too_large;
      return TimeSyncAnswer::kRttTooLarge;
    }
    // tc1 - (ts1 + rx) / 2 without forming ts1 + rx (two large ns counts could overflow); tc1 and
    // ts1 are both >= 0 here, so tc1 - ts1 cannot overflow, nor can the rtt / 2 after it.
    const std::int64_t offset = tc1_ns - ts1_ns - rtt / 2;
    if (offset > kMaxOffsetNs || offset < -kMaxOffsetNs) {  // keeps offset - offset_ns_ in range
      ++stats_.answers_malformed;
      return TimeSyncAnswer::kMalformed;
    }
    if (count_ > 0) {
      const std::int64_t d = offset - offset_ns_;
      if (d > params_.max_deviation_ns || d < -params_.max_deviation_ns) {
        ++stats_.answers_deviating;
        if (++deviating_in_row_ < kJumpSamples) return TimeSyncAnswer::kDeviating;
        restartEstimate();  // this sample is the first of the new estimate
        ++stats_.resets;
      }
    }
    deviating_in_row_ = 0;
    window_offset_[window_next_] = offset;
    window_rtt_[window_next_] = rtt;
    window_next_ = (window_next_ + 1) % kWindow;
    if (count_ < kWindow) ++count_;
    int best = 0;
    for (int i = 1; i < count_; ++i) {
      if (window_rtt_[i] < window_rtt_[best]) best = i;
    }
    offset_ns_ = window_offset_[best];
    best_rtt_ns_ = window_rtt_[best];
    last_accept_ns_ = rx_ns;
    ++accepted_since_start_;
    stats_.last_rtt_ns = rtt;
    ++stats_.answers_accepted;
    return TimeSyncAnswer::kAccepted;
  }

  // Enough recent samples to use the offset, and the last one agreed with it: after a sample
  // far from the estimate (the remote clock may have jumped) the offset is not used until the
  // jump is confirmed or a sample agrees again (stamps fall back to reception at once, and the
  // requests go out at the fast rate, so a reboot of the remote costs about 0.3 s, not 3 s).
  bool synced(std::int64_t now_ns) const {
    return accepted_since_start_ >= params_.samples_to_sync && last_accept_ns_ >= 0 &&
           deviating_in_row_ == 0 && now_ns - last_accept_ns_ <= params_.lost_after_ns;
  }
  std::int64_t offsetNs() const { return offset_ns_; }       // remote minus board
  std::int64_t bestRttNs() const { return best_rtt_ns_; }    // rtt of the sample in use (-1: none)
  const TimeSyncStats& stats() const { return stats_; }
  const TimeSyncParams& params() const { return params_; }

 private:
  void restartEstimate() {  // the window, not the counters
    count_ = 0;
    window_next_ = 0;
    accepted_since_start_ = 0;
    offset_ns_ = 0;
    best_rtt_ns_ = -1;
    deviating_in_row_ = 0;
  }

  TimeSyncParams params_;
  TimeSyncStats stats_{};
  std::int64_t pending_[kPending] = {};  // ts1 of outstanding requests; 0: free
  int pending_next_ = 0;
  std::int64_t last_request_ns_ = -1;
  std::int64_t window_offset_[kWindow] = {};
  std::int64_t window_rtt_[kWindow] = {};
  int window_next_ = 0;
  int count_ = 0;
  int accepted_since_start_ = 0;
  int deviating_in_row_ = 0;
  std::int64_t offset_ns_ = 0;
  std::int64_t best_rtt_ns_ = -1;
  std::int64_t last_accept_ns_ = -1;
};

}  // namespace mavlink
}  // namespace pampc
