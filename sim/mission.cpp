#include "sim/mission.hpp"

#include <cmath>

namespace pampc {
namespace sim {

Mission::Mission(const Scenario& s)
    : ref_(s.reference), start_m_(s.start.position_m), start_yaw_rad_(s.start.yaw_deg * M_PI / 180.0) {
  if (ref_.type == ReferenceType::kWaypoints) {
    Eigen::Vector3d prev = start_m_;
    double len = 0;
    for (const auto& w : ref_.waypoints_m) {
      len += (w - prev).norm();
      prev = w;
    }
    path_end_s_ = len / ref_.speed_m_s;
  }
}

double Mission::yawFor(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double fallback) const {
  switch (ref_.heading) {
    case HeadingMode::kTangent:
      return v.head<2>().norm() > 1e-3 ? std::atan2(v.y(), v.x()) : fallback;
    case HeadingMode::kCenter: {
      const Eigen::Vector2d d = ref_.center_m.head<2>() - p.head<2>();
      return d.norm() > 1e-3 ? std::atan2(d.y(), d.x()) : fallback;
    }
    case HeadingMode::kFixed:
    case HeadingMode::kFree:
      return ref_.yaw_deg ? *ref_.yaw_deg * M_PI / 180.0 : fallback;
  }
  return fallback;
}

ReferencePoint Mission::at(double t_s) const {
  ReferencePoint r;
  r.free_heading = (ref_.heading == HeadingMode::kFree) || !ref_.yaw_deg.has_value();
  switch (ref_.type) {
    case ReferenceType::kHover:
      r.p_m = (t_s >= ref_.start_s) ? ref_.position_m : start_m_;
      break;
    case ReferenceType::kWaypoints: {
      double s = ref_.speed_m_s * std::max(t_s, 0.0);  // arc length flown
      Eigen::Vector3d prev = start_m_;
      r.p_m = ref_.waypoints_m.back();
      for (const auto& w : ref_.waypoints_m) {
        const double len = (w - prev).norm();
        if (s <= len && len > 1e-9) {
          const Eigen::Vector3d dir = (w - prev) / len;
          r.p_m = prev + s * dir;
          r.v_m_s = ref_.speed_m_s * dir;
          break;
        }
        s -= len;
        prev = w;
      }
      break;
    }
    case ReferenceType::kCircle: {
      // phase with a linear speed ramp from rest: phi' = w t / ramp, then w
      const double w = ref_.speed_m_s / ref_.radius_m;
      const double t = std::max(t_s, 0.0);
      double phi, dphi, ddphi;
      if (ref_.ramp_s > 0 && t < ref_.ramp_s) {
        phi = 0.5 * w * t * t / ref_.ramp_s;
        dphi = w * t / ref_.ramp_s;
        ddphi = w / ref_.ramp_s;
      } else {
        phi = w * (t - 0.5 * ref_.ramp_s);
        dphi = w;
        ddphi = 0;
      }
      const double sgn = ref_.clockwise ? -1.0 : 1.0;
      phi *= sgn;
      dphi *= sgn;
      ddphi *= sgn;
      const double c = std::cos(phi), s = std::sin(phi), R = ref_.radius_m;
      r.p_m = ref_.center_m + Eigen::Vector3d(R * c, R * s, 0);
      r.v_m_s = Eigen::Vector3d(-R * s * dphi, R * c * dphi, 0);
      r.a_m_s2 = Eigen::Vector3d(-R * s * ddphi - R * c * dphi * dphi, R * c * ddphi - R * s * dphi * dphi, 0);
      break;
    }
  }
  // Heading: the tangent of a circle at rest is its direction of travel.
  Eigen::Vector3d v_dir = r.v_m_s;
  if (ref_.type == ReferenceType::kCircle && v_dir.norm() < 1e-6) {
    const Eigen::Vector3d rad = r.p_m - ref_.center_m;
    v_dir = (ref_.clockwise ? -1.0 : 1.0) * Eigen::Vector3d(-rad.y(), rad.x(), 0);
  }
  r.yaw_rad = yawFor(r.p_m, v_dir, start_yaw_rad_);
  return r;
}

}  // namespace sim
}  // namespace pampc
