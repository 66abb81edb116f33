// The app's time: S seconds since an epoch on the HAL clock's time base (double seconds, 1 ns
// resolution for ~100 days), re-based while nothing is flown so that a float board keeps its
// time resolution however long the service has run (issue 12: float seconds since start have
// about 2 ms resolution after 4.6 h and more than a tick after 36 h).
//
// The board converts every stamp it makes (the tick time, the estimate's and the point's time of
// reception) with the same base; when due() and the app says it is safe (FlightAppT::
// timeRebaseSafe(): nothing streamed, or the controller not running), rebase() moves the epoch
// to now and returns the shift, which the app (rebaseTime) and the link (their stored stamps)
// subtract. Nothing here reads a clock.
#pragma once

namespace pampc {
namespace app {

class AppTimeBase {
 public:
  explicit AppTimeBase(double rebase_after_s = 600.0) : rebase_after_s_(rebase_after_s) {}

  // App time of a HAL time (s).
  template <typename S>
  S seconds(double hal_s) const {
    return static_cast<S>(hal_s - epoch_s_);
  }
  double epoch() const { return epoch_s_; }
  // True when the app time has grown past rebase_after_s.
  bool due(double hal_s) const { return hal_s - epoch_s_ > rebase_after_s_; }
  // Moves the epoch to hal_s; returns the shift (s) the holders of app times subtract.
  double rebase(double hal_s) {
    const double shift = hal_s - epoch_s_;
    epoch_s_ = hal_s;
    return shift;
  }

 private:
  double rebase_after_s_;
  double epoch_s_ = 0.0;
};

}  // namespace app
}  // namespace pampc
