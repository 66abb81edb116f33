// The controller's memory of the point(s) of interest: which points the OCP sees this tick, the
// last usable ones standing in for a while when none arrives, and where each is at a node time.
//
// A point is usable when it is finite, its weight >= 0, the count within [1, K_MAX] and its
// stamp within stale_timeout_s of now (either way: a stamp from the future is a clock mix-up).
// An unusable tick is not a failure: the last usable points stand in for hold_s (they are world
// points: they stay where they were when they left the image), then the perception terms drop.
#pragma once

#include <cmath>

#include "firmware/common/types.hpp"
#include "firmware/messages/controller_io.hpp"
#include "firmware/ocp/pampc_problem_data.hpp"

namespace pampc {

// The measurement as the controller's point set: one point, or with K_MAX > 1 and clusters in
// the measurement its first K_MAX clusters (a cluster count outside [0, kClustersMax] gives
// count 0, which store() treats as unusable, as it does a non-finite point).
template <typename S, int K_MAX>
PoiSet<S, K_MAX> poiSetFromMeasurement(const PoiMeasurement<S>& poi) {
  PoiSet<S, K_MAX> set;
  set.count = poi.valid ? 1 : 0;
  set.position_w[0] = poi.position_w;
  set.velocity_w[0] = poi.velocity_w;
  set.weight[0] = S(1);
  if constexpr (K_MAX > 1) {
    const int n = poi.cluster_count;
    if (poi.valid && n != 0) {
      const bool count_ok = n > 0 && n <= PoiMeasurement<S>::kClustersMax;
      set.count = count_ok ? (n < K_MAX ? n : K_MAX) : 0;
      for (int k = 0; k < set.count; ++k) {
        set.position_w[k] = poi.cluster_position_w[k];
        set.velocity_w[k] = poi.velocity_w;
        set.weight[k] = poi.cluster_weight[k];
      }
    }
  }
  return set;
}

template <typename S, int K_MAX>
class PoiMemory {
 public:
  using Poi = PoiSet<S, K_MAX>;

  // What store() made of the tick's points.
  enum class Outcome { kFresh, kHeld, kDropped };

  // The tick's points at stamp_s; when unusable, the last usable ones while younger than hold_s.
  Outcome store(const Poi& points, S stamp_s, S t_now_s, S stale_timeout_s, S hold_s) {
    current_ = points;
    current_stamp_s_ = stamp_s;
    current_usable_ = usable(points, t_now_s - stamp_s, stale_timeout_s);
    if (current_usable_) {
      last_ = points;
      last_stamp_s_ = stamp_s;
      have_last_ = true;
      return Outcome::kFresh;
    }
    const S age = t_now_s - last_stamp_s_;
    if (have_last_ && age >= S(0) && age <= hold_s) {
      current_ = last_;
      current_stamp_s_ = last_stamp_s_;
      current_usable_ = true;
      return Outcome::kHeld;
    }
    return Outcome::kDropped;
  }

  // The points the OCP sees at time t_s (each moved along its velocity; count 0 when none).
  Poi atTime(S t_s) const {
    Poi p;
    p.count = 0;
    if (!current_usable_) return p;
    p.count = current_.count;
    for (int k = 0; k < current_.count; ++k) {
      p.position_w[k] = current_.position_w[k] + current_.velocity_w[k] * (t_s - current_stamp_s_);
      p.velocity_w[k] = current_.velocity_w[k];
      p.weight[k] = current_.weight[k];
    }
    return p;
  }

  // Weighted centroid of the last usable points at t_s (where the two-step heading aims); false
  // before any usable point, or when the weights sum to zero.
  bool aimPointAt(S t_s, Vec3<S>& p_w) const {
    if (!have_last_) return false;
    Vec3<S> sum = Vec3<S>::Zero();
    S w_sum = S(0);
    for (int k = 0; k < last_.count; ++k) {
      const S w = last_.weight[k];
      sum += w * (last_.position_w[k] + last_.velocity_w[k] * (t_s - last_stamp_s_));
      w_sum += w;
    }
    if (!(w_sum > S(0))) return false;
    p_w = sum / w_sum;
    return p_w.allFinite();
  }

  bool usableNow() const { return current_usable_; }

 private:
  static bool usable(const Poi& points, S age_s, S stale_timeout_s) {
    bool ok = std::isfinite(age_s) && age_s <= stale_timeout_s && age_s >= -stale_timeout_s &&
              points.count >= 1 && points.count <= K_MAX;
    for (int k = 0; ok && k < points.count; ++k) {
      ok = points.position_w[k].allFinite() && points.velocity_w[k].allFinite() &&
           std::isfinite(points.weight[k]) && points.weight[k] >= S(0);
    }
    return ok;
  }

  Poi current_{};  // what the OCP sees this tick (fresh or held)
  S current_stamp_s_ = S(0);
  bool current_usable_ = false;
  Poi last_{};     // the last usable points
  S last_stamp_s_ = S(0);
  bool have_last_ = false;
};

}  // namespace pampc
