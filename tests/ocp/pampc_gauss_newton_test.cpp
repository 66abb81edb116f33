// PampcOcp's direct Gauss-Newton blocks (stageGaussNewton / terminalGaussNewton, the SQP's fast
// path) against the dense J'WJ and J'Wr formed here from stageResidual / stageWeight (the
// residual Jacobians themselves are checked against finite differences in pampc_ocp_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "firmware/model/quaternion.hpp"
#include "firmware/ocp/pampc_ocp.hpp"
#include "tests/ocp/ocp_test_rng.hpp"

namespace pampc {
namespace {

template <typename S, int K>
struct Case {
  using Ocp = PampcOcp<S, 40, K>;  // the library's capacities (K = 1, 2)
  static constexpr int kNy = Ocp::kNy;
  using State = Vec<S, kNx>;
  using Input = Vec<S, kNu>;
};

using ocp_test::Rng;

// References (both attitude modes), points (some nodes with fewer points, some weights 0),
// camera extrinsics and exponential weight decay, all random.
template <class O>
void randomise(O& ocp, Rng& rng) {
  using S = typename O::Scalar;
  PampcCamera<S> cam;
  cam.p_B_C = rng.vec3(0.1).cast<S>();
  cam.q_B_C = rng.unitQuat().cast<S>();
  ASSERT_EQ(Status(ocp.setCamera(cam)), Status::kOk);
  PampcWeights<S> w;
  w.state_cost_exponential = S(0.3);
  w.perception_cost_exponential = S(0.5);
  w.terminal_state_scale = S(3);
  w.Q_perception_velocity = S(2);
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  for (int i = 0; i <= O::kNmax; ++i) {
    NodeReference<S> ref;
    ref.x_ref << rng.vec3(2.0).cast<S>(), rng.unitQuat().cast<S>(), rng.vec3(2.0).cast<S>();
    ref.u_ref << S(9.81 + rng()), rng.vec3(1.0).cast<S>();
    ref.free_heading = (i % 3 == 1);
    ASSERT_EQ(Status(ocp.setReference(i, ref)), Status::kOk);
  }
  for (int i = 0; i < O::kNmax; ++i) {
    PoiSet<S, O::kPoiMax> poi;
    poi.count = (i % 4 == 3) ? 0 : O::kPoiMax;
    for (int k = 0; k < O::kPoiMax; ++k) {
      poi.position_w[k] = rng.vec3(4.0).cast<S>();
      poi.velocity_w[k] = rng.vec3(1.0).cast<S>();
      poi.weight[k] = (i % 5 == 2 && k == 0) ? S(0) : S(0.5 + 0.5 * rng());
    }
    ASSERT_EQ(Status(ocp.setPoi(i, poi)), Status::kOk);
  }
}

// Largest entry difference between the direct blocks and the dense J'WJ, J'Wr, relative to the
// largest entry of the dense ones.
template <typename S, int K>
double stageMismatch(const typename Case<S, K>::Ocp& ocp, int i, const Vec<S, kNx>& x,
                     const Vec<S, kNu>& u) {
  constexpr int kNy = Case<S, K>::kNy;
  Vec<S, kNy> r, w;
  Mat<S, kNy, kNx> rx;
  Mat<S, kNy, kNu> ru;
  ocp.stageResidual(i, x, u, r, rx, ru);
  ocp.stageWeight(i, w);
  Mat<double, kNy, kNx + kNu> J;
  J << rx.template cast<double>(), ru.template cast<double>();
  const Vec<double, kNy> wd = w.template cast<double>();
  const Mat<double, kNx + kNu, kNx + kNu> H = J.transpose() * wd.asDiagonal() * J;
  const Vec<double, kNx + kNu> g = J.transpose() * wd.asDiagonal() * r.template cast<double>();

  Mat<S, kNx, kNx> Q;
  Mat<S, kNu, kNx> Sx;
  Mat<S, kNu, kNu> R;
  Vec<S, kNx> q;
  Vec<S, kNu> rr;
  ocp.stageGaussNewton(i, x, u, Q, Sx, R, q, rr);
  EXPECT_EQ(Q, Q.transpose()) << "node " << i;
  EXPECT_EQ(R, R.transpose()) << "node " << i;
  const double scale = std::max(H.cwiseAbs().maxCoeff(), g.cwiseAbs().maxCoeff());
  double d = 0;
  d = std::max(d, (Q.template cast<double>() - H.template topLeftCorner<kNx, kNx>()).cwiseAbs().maxCoeff());
  d = std::max(d, (Sx.template cast<double>() - H.template bottomLeftCorner<kNu, kNx>()).cwiseAbs().maxCoeff());
  d = std::max(d, (R.template cast<double>() - H.template bottomRightCorner<kNu, kNu>()).cwiseAbs().maxCoeff());
  d = std::max(d, (q.template cast<double>() - g.template head<kNx>()).cwiseAbs().maxCoeff());
  d = std::max(d, (rr.template cast<double>() - g.template tail<kNu>()).cwiseAbs().maxCoeff());
  return d / scale;
}

template <typename S, int K>
double terminalMismatch(const typename Case<S, K>::Ocp& ocp, const Vec<S, kNx>& x) {
  Vec<S, 9> r, w;
  Mat<S, 9, kNx> rx;
  ocp.terminalResidual(x, r, rx);
  ocp.terminalWeight(w);
  const Mat<double, 9, kNx> J = rx.template cast<double>();
  const Vec<double, 9> wd = w.template cast<double>();
  const Mat<double, kNx, kNx> H = J.transpose() * wd.asDiagonal() * J;
  const Vec<double, kNx> g = J.transpose() * wd.asDiagonal() * r.template cast<double>();
  Mat<S, kNx, kNx> Q;
  Vec<S, kNx> q;
  ocp.terminalGaussNewton(x, Q, q);
  EXPECT_EQ(Q, Q.transpose());
  const double scale = std::max(H.cwiseAbs().maxCoeff(), g.cwiseAbs().maxCoeff());
  return std::max((Q.template cast<double>() - H).cwiseAbs().maxCoeff(),
                  (q.template cast<double>() - g).cwiseAbs().maxCoeff()) / scale;
}

// Runs `trials` random (OCP, node, state, input) draws; returns the worst mismatch.
template <typename S, int K>
double worstMismatch(unsigned seed, bool perception, int trials) {
  using Ocp = typename Case<S, K>::Ocp;
  Rng rng(seed);
  auto ocp = std::make_unique<Ocp>();
  randomise(*ocp, rng);
  (void)ocp->setPerceptionEnabled(perception);
  double worst = 0;
  for (int t = 0; t < trials; ++t) {
    const int i = t % Ocp::kNmax;
    Vec<double, kNx> x;
    x << rng.vec3(2.0), rng.unitQuat(), rng.vec3(3.0);
    Vec<double, kNu> u;
    u << 9.81 + 5.0 * rng(), rng.vec3(3.0);
    worst = std::max(worst, stageMismatch<S, K>(*ocp, i, x.cast<S>(), u.cast<S>()));
    if (t % 10 == 0) {
      EXPECT_EQ(Status(ocp->setHorizon(1 + t % Ocp::kNmax, S(0.1))), Status::kOk);
      worst = std::max(worst, terminalMismatch<S, K>(*ocp, x.cast<S>()));
    }
  }
  return worst;
}

TEST(PampcGaussNewton, DirectBlocksEqualDenseJtWJWithOnePointInDouble) {
  EXPECT_LT((worstMismatch<double, 1>(11, true, 400)), 1e-13);
  EXPECT_LT((worstMismatch<double, 1>(12, false, 100)), 1e-13);
}

TEST(PampcGaussNewton, DirectBlocksEqualDenseJtWJWithTwoPointsInDouble) {
  EXPECT_LT((worstMismatch<double, 2>(13, true, 400)), 1e-13);
}

TEST(PampcGaussNewton, DirectBlocksEqualDenseJtWJInFloatToFloatRounding) {
  // Both sides from the same float Jacobians; only the summation differs.
  EXPECT_LT((worstMismatch<float, 1>(14, true, 400)), 1e-5);
  EXPECT_LT((worstMismatch<float, 2>(15, true, 200)), 1e-5);
}

}  // namespace
}  // namespace pampc
