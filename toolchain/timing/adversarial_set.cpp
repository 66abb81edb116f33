// The adversarial feedback set of pampc-timing (adversarial_set.hpp says what each family is).
#include "toolchain/timing/adversarial_set.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include "firmware/model/quaternion.hpp"
#include "firmware/solver/sqp_rti_instances.hpp"
#include "toolchain/timing/synthetic_scenario.hpp"

namespace pampc {
namespace timing {

const char* familyName(AdversarialFamily f) {
  switch (f) {
    case AdversarialFamily::kNominal: return "nominal";
    case AdversarialFamily::kEstimateJump: return "estimate-jump";
    case AdversarialFamily::kTightBounds: return "tight-bounds";
    case AdversarialFamily::kIllConditioned: return "ill-conditioned";
  }
  return "?";
}

bool parseFamily(const std::string& name, AdversarialFamily* f) {
  for (int k = 0; k < kAdversarialFamilies; ++k) {
    if (name == familyName(static_cast<AdversarialFamily>(k))) {
      *f = static_cast<AdversarialFamily>(k);
      return true;
    }
  }
  return false;
}

namespace {

constexpr int kCapacity = 80;  // pampc-timing's capacity (any --horizon-nodes it accepts)

template <typename S>
class AdversarialBench {
 public:
  using Ocp = PampcOcp<S, kCapacity>;
  using Solver = SqpRti<Ocp>;
  using Scenario = SyntheticScenario<S, kCapacity>;
  using State = Vec<S, kNx>;

  // The converged, prepared hover-to-hover problem every case starts from.
  bool setUp(int nodes, std::string* error) {
    scenario_.kind = ReferenceKind::kHover;
    if (base_ocp_->setHorizon(nodes, S(0.1)) != Status::kOk) {
      *error = "horizon refused";
      return false;
    }
    (void)base_ocp_->setPerceptionEnabled(true);
    scenario_.setReferences(*base_ocp_, 0.0);
    const Status s = scenario_.startConverged(*base_ocp_, *base_sqp_, x_);
    if (s != Status::kOk) {
      *error = std::string("initialisation failed: ") + toString(s);
      return false;
    }
    return true;
  }

  AdversarialCase run(AdversarialFamily family, int seed, int repeats, void (*toggle)(),
                      bool feedback = true) {
    std::mt19937 rng(static_cast<unsigned>(1000 * static_cast<int>(family) + seed));
    *ocp_ = *base_ocp_;
    *prepared_ = *base_sqp_;
    if (modifyProblem(family, rng)) (void)prepared_->prepare(*ocp_);  // not timed
    const State x_hat = estimate(family, rng);
    AdversarialCase c;
    c.family = family;
    c.seed = seed;
    c.feedback_us = 1e300;
    for (int r = 0; r < repeats; ++r) {
      *sqp_ = *prepared_;
      if (toggle) toggle();
      const auto t0 = std::chrono::steady_clock::now();
      if (feedback) c.status = sqp_->feedback(*ocp_, x_hat);
      const auto t1 = std::chrono::steady_clock::now();
      if (toggle) toggle();
      c.feedback_us = std::min(c.feedback_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    const auto& qc = sqp_->qp().counters();
    c.active_set_iterations = qc.last_active_set_iterations;
    c.ipm_iterations = qc.last_ipm_iterations;
    c.fallback = qc.last_used_fallback;
    // the command a controller would send: the new plan's first input, or on failure the kept one
    const Vec<S, kNu> u = sqp_->input(0);
    Vec<S, kNu> lb, ub;
    ocp_->inputBounds(0, lb, ub);
    c.command_finite = u.allFinite();
    const S slack = std::is_same<S, float>::value ? S(1e-4) : S(1e-9);
    c.command_within_bounds = c.command_finite && ((u - lb).array() >= -slack).all() &&
                              ((ub - u).array() >= -slack).all();
    return c;
  }

  AdversarialCaps caps() const {
    AdversarialCaps k;
    k.active_set_iterations = base_sqp_->qp().settings.max_iterations;
    k.ipm_iterations = base_sqp_->qp().settings.ipm_max_iterations;
    return k;
  }

 private:
  // Weights, bounds or point of the family (true if the problem changed: it is re-prepared).
  bool modifyProblem(AdversarialFamily family, std::mt19937& rng) {
    if (family == AdversarialFamily::kTightBounds) {
      PampcBounds<S> b = ocp_->bounds();
      b.min_thrust = S(8);
      b.max_thrust = S(11.5);
      b.max_bodyrate_xy = S(0.5);
      b.max_bodyrate_z = S(0.3);
      (void)ocp_->setBounds(b);
      return true;
    }
    if (family == AdversarialFamily::kIllConditioned) {
      PampcWeights<S> w = ocp_->weights();
      w.Q_perception *= S(1000);
      w.Q_perception_velocity *= S(1000);
      w.R_thrust *= S(1e-3);
      w.R_pitchroll *= S(1e-3);
      w.R_yaw *= S(1e-3);
      (void)ocp_->setWeights(w);
      // the point 0.6 m along the optical axis (a little off it) from the predicted pose
      const PampcCamera<S>& cam = ocp_->camera();
      std::uniform_real_distribution<double> off(-0.05, 0.05);
      const Vec3<S> axis_b = quat::rotate(cam.q_B_C, Vec3<S>(S(0), S(0), S(1)));
      const Vec3<S> p_b = cam.p_B_C + S(0.6) * axis_b + Vec3<S>(S(off(rng)), S(off(rng)), S(off(rng)));
      const Vec4<S> q = x_.template segment<4>(sx::kQuat);
      PoiSet<S, 1> poi;
      poi.count = 1;
      poi.position_w[0] = x_.template segment<3>(sx::kPos) + quat::rotate(q, p_b);
      poi.velocity_w[0].setZero();
      poi.weight[0] = S(1);
      for (int i = 0; i < ocp_->horizonNodes(); ++i) (void)ocp_->setPoi(i, poi);
      return true;
    }
    return false;
  }

  State estimate(AdversarialFamily family, std::mt19937& rng) const {
    State x = prepared_->state(0);
    if (family == AdversarialFamily::kNominal) {
      std::normal_distribution<double> n(0.0, 1e-3);
      for (int j : {0, 1, 2, 7, 8, 9}) x[j] += S(n(rng));
      return x;
    }
    const double pos = family == AdversarialFamily::kIllConditioned ? 0.5 : 3.0;
    const double vel = family == AdversarialFamily::kIllConditioned ? 0.5 : 4.0;
    const double tilt = family == AdversarialFamily::kIllConditioned ? 0.2 : 60.0 * M_PI / 180.0;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int j = 0; j < 3; ++j) x[sx::kPos + j] += S(pos * u(rng));
    for (int j = 0; j < 3; ++j) x[sx::kVel + j] += S(vel * u(rng));
    // a rotation of up to `tilt` about a random horizontal axis, then a random heading change
    const double az = M_PI * u(rng), angle = tilt * 0.5 * (1.0 + u(rng));
    const Vec3<S> rv(S(angle * std::cos(az)), S(angle * std::sin(az)), S(M_PI * u(rng)));
    Vec4<S> q = quat::multiply(quat::fromRotationVector(rv), Vec4<S>(x.template segment<4>(sx::kQuat)));
    (void)quat::normalise(q);
    x.template segment<4>(sx::kQuat) = q;
    return x;
  }

  Scenario scenario_;
  State x_ = State::Zero();
  // hundreds of kB each: on the heap (host tool)
  std::unique_ptr<Ocp> base_ocp_ = std::make_unique<Ocp>();
  std::unique_ptr<Ocp> ocp_ = std::make_unique<Ocp>();
  std::unique_ptr<Solver> base_sqp_ = std::make_unique<Solver>();
  std::unique_ptr<Solver> prepared_ = std::make_unique<Solver>();
  std::unique_ptr<Solver> sqp_ = std::make_unique<Solver>();
};

template <typename S>
bool runIn(const AdversarialOptions& o, std::vector<AdversarialCase>* out, AdversarialCaps* caps,
           std::string* error) {
  auto bench = std::make_unique<AdversarialBench<S>>();
  if (!bench->setUp(o.horizon_nodes, error)) return false;
  *caps = bench->caps();
  if (o.single) {
    out->push_back(bench->run(o.single_family, o.single_seed, 1, o.toggle_collect, o.single_feedback));
    return true;
  }
  for (int f = 0; f < kAdversarialFamilies; ++f)
    for (int seed = 0; seed < o.seeds; ++seed)
      out->push_back(bench->run(static_cast<AdversarialFamily>(f), seed, o.repeats, nullptr));
  return true;
}

}  // namespace

bool runAdversarialSet(bool in_float, const AdversarialOptions& o, std::vector<AdversarialCase>* out,
                       AdversarialCaps* caps, std::string* error) {
  return in_float ? runIn<float>(o, out, caps, error) : runIn<double>(o, out, caps, error);
}

}  // namespace timing
}  // namespace pampc
