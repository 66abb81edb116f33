#include "firmware/ocp/pampc_ocp.hpp"
#include "tests/ocp/ocp_test_rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/model/quaternion.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/value_range_probe.hpp"

namespace pampc {
namespace {

using Ocp = PampcOcp<double, 40, 2>;  // the library's capacity (compiled once there)
using OcpF = PampcOcp<float, 40, 2>;
using State = Vec<double, kNx>;
using Input = Vec<double, kNu>;

using ocp_test::Rng;

State hoverState(const Vec3<double>& p = Vec3<double>::Zero()) {
  State x = State::Zero();
  x.segment<3>(sx::kPos) = p;
  x.segment<4>(sx::kQuat) = quat::identity<double>();
  return x;
}

State randomState(Rng& rng) {
  State x;
  x << rng.vec3(2.0), rng.unitQuat(), rng.vec3(3.0);
  return x;
}

Input randomInput(Rng& rng) {
  Input u;
  u << 9.81 + 5.0 * rng(), rng.vec3(3.0);
  return u;
}

// An OCP with random references, points (some inactive) and camera extrinsics.
template <class O>
void randomise(O& ocp, Rng& rng, bool free_heading_all = false) {
  using S = typename O::Scalar;
  PampcCamera<S> cam;
  cam.fov_band_px = S(0);  // the band's rows are a damping term, not a derivative (perception_residual.hpp)
  cam.p_B_C = rng.vec3(0.1).cast<S>();
  cam.q_B_C = rng.unitQuat().cast<S>();
  ASSERT_EQ(Status(ocp.setCamera(cam)), Status::kOk);
  for (int i = 0; i <= O::kNmax; ++i) {
    NodeReference<S> ref;
    ref.x_ref << rng.vec3(2.0).cast<S>(), rng.unitQuat().cast<S>(), rng.vec3(2.0).cast<S>();
    ref.u_ref << S(9.81 + rng()), rng.vec3(1.0).cast<S>();
    ref.free_heading = free_heading_all || (i % 3 == 1);
    ASSERT_EQ(Status(ocp.setReference(i, ref)), Status::kOk);
  }
  for (int i = 0; i < O::kNmax; ++i) {
    PoiSet<S, O::kPoiMax> poi;
    poi.count = (i % 4 == 3) ? 1 : O::kPoiMax;
    for (int k = 0; k < O::kPoiMax; ++k) {
      poi.position_w[k] = rng.vec3(4.0).cast<S>();
      poi.velocity_w[k] = rng.vec3(1.0).cast<S>();
      poi.weight[k] = S(0.5 + 0.5 * rng());
    }
    ASSERT_EQ(Status(ocp.setPoi(i, poi)), Status::kOk);
  }
}

constexpr double kDifferenceStep = 1e-6;  // of the central differences below

// The stage residual at x, u moved by +h and by -h in coordinate j (state, then input).
void residualsAroundCoordinate(const Ocp& ocp, int i, const State& x, const Input& u, int j,
                               double h, Vec<double, Ocp::kNy>& rp, Vec<double, Ocp::kNy>& rm) {
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  State xp = x, xm = x;
  Input up = u, um = u;
  if (j < kNx) { xp[j] += h; xm[j] -= h; }
  else { up[j - kNx] += h; um[j - kNx] -= h; }
  ocp.stageResidual(i, xp, up, rp, jx, ju);
  ocp.stageResidual(i, xm, um, rm, jx, ju);
}

// The field-of-view rows are zero inside the image (less its margin) and grow outside it: a
// kink at the border (and at the edge of their reach). True if a central-difference step in
// any coordinate crosses it (a row zero on one side, not on the other).
bool stepCrossesFieldOfViewBorder(const Ocp& ocp, int i, const State& x, const Input& u) {
  Vec<double, Ocp::kNy> rp, rm;
  for (int j = 0; j < kNx + kNu; ++j) {
    residualsAroundCoordinate(ocp, i, x, u, j, kDifferenceStep, rp, rm);
    for (int k = 0; k < Ocp::kPoiMax; ++k)
      for (int row = Ocp::rowPoiFov(k); row < Ocp::rowPoiFov(k) + Ocp::kPoiFovRows; ++row)
        if ((rp[row] == 0.0) != (rm[row] == 0.0)) return true;
  }
  return false;
}

// The stage residual rows of the two attitude modes and of the point's image are smooth except
// where the hemisphere switches (q_ref . q = 0), the depth crosses a kink of the depth floor, or
// the point crosses the border of the field-of-view rows.
bool nearNonSmoothPoint(const Ocp& ocp, int i, const State& x, const Input& u) {
  if (stepCrossesFieldOfViewBorder(ocp, i, x, u)) return true;
  const NodeReference<double>& ref = ocp.reference(i);
  if (!ref.free_heading &&
      std::abs(ref.x_ref.segment<4>(sx::kQuat).dot(x.segment<4>(sx::kQuat))) < 1e-3)
    return true;
  const PoiSet<double, 2>& poi = ocp.poi(i);
  for (int k = 0; k < poi.count; ++k) {
    CameraProjection<double> p;
    ocp.cameraModel().project(x, u, poi.position_w[k], poi.velocity_w[k], p);
    const double a = ocp.cameraModel().minDepth();
    if (std::abs(p.p_c[2]) < 1e-4 || std::abs(p.p_c[2] - 2 * a) < 1e-4) return true;
  }
  return false;
}

Mat<double, Ocp::kNy, kNx + kNu> stageDifferences(const Ocp& ocp, int i, const State& x,
                                                  const Input& u) {
  Mat<double, Ocp::kNy, kNx + kNu> fd;
  Vec<double, Ocp::kNy> rp, rm;
  for (int j = 0; j < kNx + kNu; ++j) {
    residualsAroundCoordinate(ocp, i, x, u, j, kDifferenceStep, rp, rm);
    fd.col(j) = (rp - rm) / (2 * kDifferenceStep);
  }
  return fd;
}

TEST(PampcOcp, StageResidualJacobiansMatchCentralDifferences) {
  Rng rng(3);
  int checked = 0, free_heading = 0, perception_rows = 0;
  for (int trial = 0; trial < 120; ++trial) {
    Ocp ocp;
    randomise(ocp, rng);
    for (int i = 0; i < Ocp::kNmax; ++i) {
      const State x = randomState(rng);
      const Input u = randomInput(rng);
      if (nearNonSmoothPoint(ocp, i, x, u)) continue;
      Vec<double, Ocp::kNy> r;
      Mat<double, Ocp::kNy, kNx> jx;
      Mat<double, Ocp::kNy, kNu> ju;
      ocp.stageResidual(i, x, u, r, jx, ju);
      ASSERT_TRUE(r.allFinite());
      Mat<double, Ocp::kNy, kNx + kNu> an;
      an << jx, ju;
      const auto fd = stageDifferences(ocp, i, x, u);
      for (int row = 0; row < Ocp::kNy; ++row) {
        const double err = (an.row(row) - fd.row(row)).norm() / (1.0 + fd.row(row).norm());
        ASSERT_LT(err, 1e-6) << "trial " << trial << " node " << i << " row " << row;
      }
      Vec<double, Ocp::kNy> w;
      ocp.stageWeight(i, w);
      perception_rows += (w.segment<4>(Ocp::kRowPoi).array() > 0).count();
      free_heading += ocp.reference(i).free_heading;
      ++checked;
    }
  }
  EXPECT_GE(checked, 1000);
  EXPECT_GT(free_heading, 300);
  EXPECT_GT(perception_rows, 1000);
}

// Float tolerance: the 1e-3 on every target (on 32-bit ARM thanks to exact float
// division in Eigen, see firmware/common/eigen_exact_float.hpp; without it 1.7e-2).
constexpr double kFloatJacobianTolerance = 1e-3;

TEST(PampcOcp, FloatStageResidualJacobiansMatchCentralDifferencesOfTheDoubleProblem) {
  Rng rng(4);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    // the same random problem in both scalar types
    Rng rng_d = rng, rng_f = rng;
    Ocp ocp;
    OcpF ocp_f;
    randomise(ocp, rng_d);
    randomise(ocp_f, rng_f);
    rng = rng_d;
    for (int i = 0; i < Ocp::kNmax; ++i) {
      const State x = randomState(rng).cast<float>().cast<double>();
      const Input u = randomInput(rng).cast<float>().cast<double>();
      if (nearNonSmoothPoint(ocp, i, x, u)) continue;
      Vec<float, OcpF::kNy> r;
      Mat<float, OcpF::kNy, kNx> jx;
      Mat<float, OcpF::kNy, kNu> ju;
      ocp_f.stageResidual(i, x.cast<float>(), u.cast<float>(), r, jx, ju);
      Mat<double, Ocp::kNy, kNx + kNu> an;
      an << jx.cast<double>(), ju.cast<double>();
      const auto fd = stageDifferences(ocp, i, x, u);
      for (int row = 0; row < Ocp::kNy; ++row) {
        const double err = (an.row(row) - fd.row(row)).norm() / (1.0 + fd.row(row).norm());
        ASSERT_LT(err, kFloatJacobianTolerance) << "trial " << trial << " node " << i << " row " << row;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 900);
}

TEST(PampcOcp, TerminalResidualJacobianMatchesCentralDifferencesInBothAttitudeModes) {
  Rng rng(5);
  int checked[2] = {0, 0};
  for (int trial = 0; trial < 1000; ++trial) {
    Ocp ocp;
    const bool free_heading = trial % 2;
    NodeReference<double> ref;
    ref.x_ref << rng.vec3(2.0), rng.unitQuat(), rng.vec3(2.0);
    ref.free_heading = free_heading;
    ASSERT_EQ(ocp.setHorizon(7, 0.05), Status::kOk);
    ASSERT_EQ(Status(ocp.setReference(7, ref)), Status::kOk);
    const State x = randomState(rng);
    if (!free_heading && std::abs(ref.x_ref.segment<4>(sx::kQuat).dot(x.segment<4>(sx::kQuat))) < 1e-3)
      continue;
    Vec<double, Ocp::kNyN> r, rp, rm;
    Mat<double, Ocp::kNyN, kNx> j, jdummy;
    ocp.terminalResidual(x, r, j);
    for (int c = 0; c < kNx; ++c) {
      State xp = x, xm = x;
      xp[c] += 1e-6;
      xm[c] -= 1e-6;
      ocp.terminalResidual(xp, rp, jdummy);
      ocp.terminalResidual(xm, rm, jdummy);
      const Vec<double, Ocp::kNyN> fd = (rp - rm) / 2e-6;
      ASSERT_LT((j.col(c) - fd).norm() / (1.0 + fd.norm()), 1e-6) << "trial " << trial;
    }
    // the terminal rows are the state rows of a stage with the same reference
    EXPECT_LT((r.segment<3>(0) - (x.segment<3>(sx::kPos) - ref.x_ref.segment<3>(sx::kPos))).norm(), 1e-12);
    ++checked[free_heading];
  }
  EXPECT_GT(checked[0], 400);
  EXPECT_GT(checked[1], 400);
}

TEST(PampcOcp, HeadingResidualApproximatesTheRotationVectorForSmallErrors) {
  Rng rng(6);
  for (int trial = 0; trial < 200; ++trial) {
    Ocp ocp;
    NodeReference<double> ref;
    const Vec4<double> q_ref = rng.unitQuat();
    ref.x_ref.segment<4>(sx::kQuat) = q_ref;
    ASSERT_EQ(Status(ocp.setReference(0, ref)), Status::kOk);
    ref.free_heading = true;
    ASSERT_EQ(Status(ocp.setReference(1, ref)), Status::kOk);
    const Vec3<double> delta = rng.vec3(1e-3);  // body-frame rotation error
    State x = hoverState();
    x.segment<4>(sx::kQuat) = quat::multiply(q_ref, quat::fromRotationVector(delta));
    Vec<double, Ocp::kNy> r;
    Mat<double, Ocp::kNy, kNx> jx;
    Mat<double, Ocp::kNy, kNu> ju;
    ocp.stageResidual(0, x, Input::Zero(), r, jx, ju);
    EXPECT_LT((r.segment<3>(Ocp::kRowAtt) - delta).norm(), 1e-6);
    // free heading: squared norm is the tilt part (x, y) of the error only
    ocp.stageResidual(1, x, Input::Zero(), r, jx, ju);
    const double tilt2 = delta[0] * delta[0] + delta[1] * delta[1];
    EXPECT_NEAR(r.segment<3>(Ocp::kRowAtt).squaredNorm(), tilt2, 1e-8);
  }
}

TEST(PampcOcp, FreeHeadingResidualIsInvariantToHeadingRotation) {
  Rng rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    Ocp ocp;
    randomise(ocp, rng, /*free_heading_all=*/true);
    const int i = trial % Ocp::kNmax;
    State x = randomState(rng);
    const Input u = randomInput(rng);
    // rotate the vehicle about its own z axis (heading), keep position and velocity
    State x_yawed = x;
    x_yawed.segment<4>(sx::kQuat) =
        quat::multiply(Vec4<double>(x.segment<4>(sx::kQuat)), quat::fromYaw(3.0 * rng()));
    Vec<double, Ocp::kNy> r1, r2;
    Mat<double, Ocp::kNy, kNx> jx;
    Mat<double, Ocp::kNy, kNu> ju;
    ocp.stageResidual(i, x, u, r1, jx, ju);
    ocp.stageResidual(i, x_yawed, u, r2, jx, ju);
    EXPECT_LT((r1.head<9>() - r2.head<9>()).norm(), 1e-12);
    EXPECT_LT((r1.tail<kNu>() - r2.tail<kNu>()).norm(), 1e-12);
    Vec<double, Ocp::kNyN> t1, t2;
    Mat<double, Ocp::kNyN, kNx> jn;
    ocp.terminalResidual(x, t1, jn);
    ocp.terminalResidual(x_yawed, t2, jn);
    EXPECT_LT((t1 - t2).norm(), 1e-12);
    // a level vehicle: heading rotation about world z is the same thing
    State level = hoverState(x.segment<3>(sx::kPos));
    State level_yawed = level;
    level_yawed.segment<4>(sx::kQuat) = quat::fromYaw(2.0);
    ocp.terminalResidual(level, t1, jn);
    ocp.terminalResidual(level_yawed, t2, jn);
    EXPECT_LT((t1 - t2).norm(), 1e-12);
  }
  // while a tracked heading does see it
  Ocp ocp;
  NodeReference<double> ref;
  ref.x_ref.segment<4>(sx::kQuat) = quat::identity<double>();
  ASSERT_EQ(Status(ocp.setReference(ocp.horizonNodes(), ref)), Status::kOk);
  State yawed = hoverState();
  yawed.segment<4>(sx::kQuat) = quat::fromYaw(0.5);
  Vec<double, Ocp::kNyN> t;
  Mat<double, Ocp::kNyN, kNx> jn;
  ocp.terminalResidual(yawed, t, jn);
  EXPECT_NEAR(t[Ocp::kRowAtt + 2], 2.0 * std::sin(0.25), 1e-12);
}

TEST(PampcOcp, ResidualOfQAndMinusQIsTheSame) {
  Rng rng(8);
  for (int trial = 0; trial < 500; ++trial) {
    Ocp ocp;
    randomise(ocp, rng);
    const int i = trial % Ocp::kNmax;
    const State x = randomState(rng);
    State x_neg = x;
    x_neg.segment<4>(sx::kQuat) *= -1.0;
    const Input u = randomInput(rng);
    Vec<double, Ocp::kNy> r1, r2;
    Mat<double, Ocp::kNy, kNx> jx;
    Mat<double, Ocp::kNy, kNu> ju;
    ocp.stageResidual(i, x, u, r1, jx, ju);
    ocp.stageResidual(i, x_neg, u, r2, jx, ju);
    EXPECT_LT((r1 - r2).norm(), 1e-9 * (1.0 + r1.norm())) << "node " << i;
  }
}

TEST(PampcOcp, PerceptionWeightsFollowEnableCountAndPointWeight) {
  Ocp ocp;
  PampcWeights<double> w;
  w.Q_perception = 7.0;
  w.Q_perception_velocity = 3.0;
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  PoiSet<double, 2> poi;
  poi.count = 1;
  poi.position_w[0] = Vec3<double>(2, 0, -2);
  poi.velocity_w[0].setZero();
  poi.weight[0] = 0.5;
  ASSERT_EQ(Status(ocp.setPoi(0, poi)), Status::kOk);
  Vec<double, Ocp::kNy> wt;
  ocp.stageWeight(0, wt);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiPosition(0)], 3.5);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiPosition(0) + 1], 3.5);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiVelocity(0)], 1.5);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiVelocity(0) + 1], 1.5);
  // the node's poi count is 1: the second point's rows are off
  EXPECT_EQ(wt.segment<4>(Ocp::rowPoiPosition(1)).norm(), 0.0);
  // a node without points has no perception weight
  ocp.stageWeight(1, wt);
  EXPECT_EQ(wt.segment<8>(Ocp::kRowPoi).norm(), 0.0);
  // disabled: zero everywhere, and the rows are zero
  ASSERT_EQ(Status(ocp.setPerceptionEnabled(false)), Status::kOk);
  ocp.stageWeight(0, wt);
  EXPECT_EQ(wt.segment<8>(Ocp::kRowPoi).norm(), 0.0);
  Vec<double, Ocp::kNy> r;
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  State x = hoverState();
  x.segment<4>(sx::kQuat) = quat::fromYaw(1.0);
  ocp.stageResidual(0, x, Input(9.81, 0.1, 0.2, 0.3), r, jx, ju);
  EXPECT_EQ(r.segment<2 * Ocp::kRowsPerPoi>(Ocp::kRowPoi).norm(), 0.0);
  // re-enabled: the weights come back
  ASSERT_EQ(Status(ocp.setPerceptionEnabled(true)), Status::kOk);
  ocp.stageWeight(0, wt);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiPosition(0)], 3.5);
  ocp.stageResidual(0, x, Input(9.81, 0.1, 0.2, 0.3), r, jx, ju);
  EXPECT_GT(r.segment<4>(Ocp::kRowPoi).norm(), 0.1);
}

// Two points at node 0 for a level vehicle at rest at (0, 0, 2): one on the default camera's
// optical axis (45 deg down, ahead), one 0.3 m to the left of it. Returns the stage residual.
Vec<double, Ocp::kNy> residualOfTwoPointsAhead(Ocp& ocp) {
  PoiSet<double, 2> poi;
  poi.count = 2;
  poi.position_w[0] = Vec3<double>(1.5, 0.0, 0.5);
  poi.position_w[1] = Vec3<double>(1.5, 0.3, 0.5);
  poi.velocity_w[0].setZero();
  poi.velocity_w[1].setZero();
  poi.weight = {1.0, 1.0};
  EXPECT_EQ(Status(ocp.setPoi(0, poi)), Status::kOk);
  Vec<double, Ocp::kNy> r;
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  ocp.stageResidual(0, hoverState(Vec3<double>(0, 0, 2)), Input(9.81, 0, 0, 0), r, jx, ju);
  return r;
}

// Default camera: 45 deg down, no offset. A point ahead and below at 45 deg sits at the image
// centre of a level vehicle at rest; one to the left has u < 0 (normalised: -p_left / depth).
TEST(PampcOcp, PerceptionRowsAreNormalisedImageCoordinates) {
  Ocp ocp;
  ASSERT_EQ(Status(ocp.setPerceptionResidual(PerceptionResidualForm::kImagePlane)), Status::kOk);
  Vec<double, Ocp::kNy> r = residualOfTwoPointsAhead(ocp);
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  EXPECT_LT(r.segment<4>(Ocp::rowPoiPosition(0)).norm(), 1e-6);  // centre and at rest
  const double depth = 1.5 * std::sqrt(2.0);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(1)], -0.3 / depth, 1e-6);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(1) + 1], 0.0, 1e-6);
  // flying forward at 1 m/s the point moves down in the image (v_dot > 0)
  State moving = hoverState(Vec3<double>(0, 0, 2));
  moving[sx::kVel] = 1.0;
  ocp.stageResidual(0, moving, Input(9.81, 0, 0, 0), r, jx, ju);
  EXPECT_GT(r[Ocp::rowPoiVelocity(0) + 1], 0.1);
}

// The default bearing form: (b_x, b_y, 1 - b_z) with b = p_c / sqrt(|p_c|^2 + min_depth^2).
TEST(PampcOcp, PerceptionRowsAreTheBearingByDefault) {
  Ocp ocp;
  EXPECT_EQ(ocp.perceptionResidual(), PerceptionResidualForm::kBearing);
  const Vec<double, Ocp::kNy> r = residualOfTwoPointsAhead(ocp);
  const double depth = 1.5 * std::sqrt(2.0), a = 0.1;
  EXPECT_NEAR(r[Ocp::rowPoiPosition(0)], 0.0, 1e-6);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(0) + 2], 1.0 - depth / std::sqrt(depth * depth + a * a), 1e-6);
  const double rho = std::sqrt(depth * depth + 0.09 + a * a);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(1)], -0.3 / rho, 1e-6);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(1) + 1], 0.0, 1e-6);
  EXPECT_NEAR(r[Ocp::rowPoiPosition(1) + 2], 1.0 - depth / rho, 1e-6);
  EXPECT_EQ(r.segment<2>(Ocp::rowPoiFov(0)).norm(), 0.0);  // inside the image
}

// Weights per pixel: the rows stay normalised, their weights are Q fx^2, Q fy^2, Q fx fy
// (position) and Q_v fx^2, Q_v fy^2 (velocity). An old tuning converted as Q / (fx fy) is the
// same problem.
TEST(PampcOcp, PerceptionWeightsPerPixelScaleWithTheFocalLengths) {
  Ocp normalised, pixel;
  EXPECT_EQ(pixel.perceptionWeightUnit(), PerceptionWeightUnit::kNormalised);  // the default
  ASSERT_EQ(Status(pixel.setPerceptionWeightUnit(PerceptionWeightUnit::kPixel)), Status::kOk);
  PampcWeights<double> w;
  w.Q_perception /= 260.0 * 260.0;
  w.Q_perception_velocity /= 260.0 * 260.0;
  ASSERT_EQ(Status(pixel.setWeights(w)), Status::kOk);
  residualOfTwoPointsAhead(normalised);
  residualOfTwoPointsAhead(pixel);
  Vec<double, Ocp::kNy> w_n, w_p;
  normalised.stageWeight(0, w_n);
  pixel.stageWeight(0, w_p);
  EXPECT_NEAR((w_n - w_p).norm(), 0.0, 1e-9 * w_n.norm());
  EXPECT_GT(w_p[Ocp::rowPoiPosition(1)], 1.0);  // the second point is weighted too

  PampcCamera<double> cam;
  cam.fx = 300;
  cam.fy = 200;
  ASSERT_EQ(Status(pixel.setCamera(cam)), Status::kOk);  // the weights follow the camera
  pixel.stageWeight(0, w_p);
  const int r = Ocp::rowPoiPosition(0), rv = Ocp::rowPoiVelocity(0);
  EXPECT_NEAR(w_p[r], w.Q_perception * 300 * 300, 1e-12);
  EXPECT_NEAR(w_p[r + 1], w.Q_perception * 200 * 200, 1e-12);
  EXPECT_NEAR(w_p[r + 2], w.Q_perception * 300 * 200, 1e-12);
  EXPECT_NEAR(w_p[rv], w.Q_perception_velocity * 300 * 300, 1e-12);
  EXPECT_NEAR(w_p[rv + 1], w.Q_perception_velocity * 200 * 200, 1e-12);
  EXPECT_DOUBLE_EQ(w_p[Ocp::rowPoiFov(0)], w.Q_field_of_view);  // the constraint keeps its weight
  // back to normalised: the plain weights again
  ASSERT_EQ(Status(pixel.setPerceptionWeightUnit(PerceptionWeightUnit::kNormalised)), Status::kOk);
  pixel.stageWeight(0, w_p);
  EXPECT_DOUBLE_EQ(w_p[r], w.Q_perception);
}

// What the unit is for: with weights per pixel a point the same number of pixels off centre
// costs the same with a focal length of 260 and of 520 px (to the bearing's first order); with
// normalised weights the longer lens pays a quarter.
TEST(PampcOcp, PixelWeightsCostTheSamePixelOffsetTheSameWithAnyFocalLength) {
  const double pixels = 30.0, depth = 1.5 * std::sqrt(2.0);
  double cost[2][2];  // [unit][lens]
  for (int unit = 0; unit < 2; ++unit) {
    for (int lens = 0; lens < 2; ++lens) {
      const double f = lens == 0 ? 260.0 : 520.0;
      Ocp ocp;
      PampcCamera<double> cam;
      cam.fx = cam.fy = f;
      ASSERT_EQ(Status(ocp.setCamera(cam)), Status::kOk);
      if (unit == 1) {
        ASSERT_EQ(Status(ocp.setPerceptionWeightUnit(PerceptionWeightUnit::kPixel)), Status::kOk);
      }
      PoiSet<double, 2> poi;
      poi.count = 1;
      // the default camera looks 45 deg down and ahead; the point lies `pixels` to the left
      poi.position_w[0] = Vec3<double>(1.5, depth * pixels / f, 0.5);
      poi.velocity_w[0].setZero();
      poi.weight[0] = 1.0;
      ASSERT_EQ(Status(ocp.setPoi(0, poi)), Status::kOk);
      Vec<double, Ocp::kNy> res, wt;
      Mat<double, Ocp::kNy, kNx> jx;
      Mat<double, Ocp::kNy, kNu> ju;
      ocp.stageResidual(0, hoverState(Vec3<double>(0, 0, 2)), Input(9.81, 0, 0, 0), res, jx, ju);
      ocp.stageWeight(0, wt);
      const auto rows = res.segment<3>(Ocp::rowPoiPosition(0));
      cost[unit][lens] = rows.cwiseProduct(rows).dot(wt.segment<3>(Ocp::rowPoiPosition(0)));
      EXPECT_GT(cost[unit][lens], 0.0);
    }
  }
  EXPECT_NEAR(cost[1][1] / cost[1][0], 1.0, 0.02);   // per pixel: the same cost
  EXPECT_NEAR(cost[0][1] / cost[0][0], 0.25, 0.02);  // normalised: a quarter
}

// A unit that is not one, or pixel weights that overflow the scalar, are refused and the old
// unit (and camera) kept.
TEST(PampcOcp, PerceptionWeightUnitRefusesUnknownValuesAndOverflow) {
  OcpF ocp;
  EXPECT_EQ(Status(ocp.setPerceptionWeightUnit(static_cast<PerceptionWeightUnit>(7))), Status::kInvalidArgument);
  EXPECT_EQ(ocp.perceptionWeightUnit(), PerceptionWeightUnit::kNormalised);
  PampcWeights<float> w;
  w.Q_perception = float(kMaxCostWeight);  // the largest weight in range
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  PampcCamera<float> far;
  far.fx = 1e16f;  // in normalised units harmless; 1e8 * fx^2 = 1e40 is not finite in float
  far.width_px = 3e16f;
  far.cx_px = 1.5e16f;
  ASSERT_EQ(Status(ocp.setCamera(far)), Status::kOk);
  EXPECT_EQ(Status(ocp.setPerceptionWeightUnit(PerceptionWeightUnit::kPixel)), Status::kInvalidArgument);
  EXPECT_EQ(ocp.perceptionWeightUnit(), PerceptionWeightUnit::kNormalised);
  ASSERT_EQ(Status(ocp.setWeights(PampcWeights<float>())), Status::kOk);
  ASSERT_EQ(Status(ocp.setCamera(PampcCamera<float>())), Status::kOk);
  ASSERT_EQ(Status(ocp.setPerceptionWeightUnit(PerceptionWeightUnit::kPixel)), Status::kOk);
  PampcCamera<float> cam;
  cam.fx = 1e19f;  // fx^2 = 1e38 is finite in float, Q_perception fx^2 is not
  cam.width_px = 3e19f;
  cam.cx_px = 1.5e19f;
  EXPECT_EQ(Status(ocp.setCamera(cam)), Status::kInvalidArgument);
  EXPECT_EQ(ocp.camera().fx, 260.0f);
  Vec<float, OcpF::kNy> wt;
  for (int i = 0; i < OcpF::kNmax; ++i) {
    ocp.stageWeight(i, wt);
    EXPECT_TRUE(wt.allFinite());
  }
}

// The field-of-view rows carry Q_field_of_view (not scaled by the point's weight or the decay).
TEST(PampcOcp, FieldOfViewRowsCarryTheirOwnWeightAndRefuseAMarginThatLeavesNoImage) {
  Ocp ocp;
  PampcWeights<double> w;
  w.Q_field_of_view = 300;
  w.perception_cost_exponential = 1.0;
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  PoiSet<double, 2> poi;
  poi.count = 1;
  poi.position_w[0] = Vec3<double>(1.5, 0.0, 0.5);
  poi.position_w[1].setZero();
  poi.velocity_w[0].setZero();
  poi.velocity_w[1].setZero();
  poi.weight = {0.5, 0.0};
  ASSERT_EQ(Status(ocp.setPoi(3, poi)), Status::kOk);
  Vec<double, Ocp::kNy> wt;
  ocp.stageWeight(3, wt);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiFov(0)], 300.0);
  EXPECT_DOUBLE_EQ(wt[Ocp::rowPoiFov(0) + 1], 300.0);
  EXPECT_EQ(wt[Ocp::rowPoiFov(1)], 0.0);  // no second point
  EXPECT_LT(wt[Ocp::rowPoiPosition(0)], 0.5 * w.Q_perception);  // the preference is decayed
  PampcCamera<double> c;
  c.fov_margin_px = 240;  // = cy: nothing left above the principal point
  EXPECT_EQ(Status(ocp.setCamera(c)), Status::kInvalidArgument);
  c.fov_margin_px = -1;
  EXPECT_EQ(Status(ocp.setCamera(c)), Status::kInvalidArgument);
  c.fov_margin_px = NAN;
  EXPECT_EQ(Status(ocp.setCamera(c)), Status::kNonFiniteInput);
  c = PampcCamera<double>();
  for (double reach : {0.0, -5.0, 90.5}) {
    c.fov_reach_deg = reach;
    EXPECT_EQ(Status(ocp.setCamera(c)), Status::kInvalidArgument) << reach;
  }
  c.fov_reach_deg = NAN;
  EXPECT_EQ(Status(ocp.setCamera(c)), Status::kNonFiniteInput);
  c.fov_reach_deg = 90.0;
  EXPECT_EQ(Status(ocp.setCamera(c)), Status::kOk);
}

// The field-of-view rows hold a point in view, they do not bring one in: switched off at every
// node while the point seen from the given state is beyond their reach (behind the camera).
TEST(PampcOcp, FieldOfViewHoldsOnlyWhileThePointIsWithinReachOfTheImage) {
  Ocp ocp;
  PampcWeights<double> w;
  w.Q_field_of_view = 1000;
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  const State x = hoverState(Vec3<double>(0, 0, 1));
  const CameraModel<double>& cam = ocp.cameraModel();
  auto world = [&](const Vec3<double>& p_c) -> Vec3<double> {
    return x.segment<3>(sx::kPos) + quat::toRotationMatrix(Vec4<double>(x.segment<4>(sx::kQuat))) *
                                        (cam.p_B_C() + quat::toRotationMatrix(cam.q_B_C()) * p_c);
  };
  auto fovRowsAt = [&](const Vec3<double>& p_c, bool* held) -> Vec2<double> {
    PoiSet<double, 2> poi;
    poi.count = 1;
    poi.position_w[0] = world(p_c);
    poi.position_w[1].setZero();
    poi.velocity_w[0].setZero();
    poi.velocity_w[1].setZero();
    poi.weight = {1.0, 0.0};
    for (int i = 0; i < Ocp::kNmax; ++i) EXPECT_EQ(Status(ocp.setPoi(i, poi)), Status::kOk);
    *held = ocp.holdFieldOfViewFrom(x);
    Vec<double, Ocp::kNy> r;
    Mat<double, Ocp::kNy, kNx> jx;
    Mat<double, Ocp::kNy, kNu> ju;
    ocp.stageResidual(3, x, Input(9.81, 0, 0, 0), r, jx, ju);
    return r.segment<2>(Ocp::rowPoiFov(0));
  };
  bool held = false;
  EXPECT_EQ(fovRowsAt(Vec3<double>(0.2, 0.1, 2.0), &held), Vec2<double>::Zero());  // in view: held, inside
  EXPECT_TRUE(held);
  EXPECT_GT(fovRowsAt(Vec3<double>(3.0, 0.0, 2.0), &held)[0], 0.0);  // 56 deg off: outside, within reach
  EXPECT_TRUE(held);
  EXPECT_TRUE(ocp.fieldOfViewHeld());
  EXPECT_EQ(fovRowsAt(Vec3<double>(0.3, 0.2, -2.0), &held), Vec2<double>::Zero());  // behind: not held
  EXPECT_FALSE(held);
  EXPECT_FALSE(ocp.fieldOfViewHeld());
  w.Q_field_of_view = 0;  // unweighted: never held
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  EXPECT_FALSE(ocp.holdFieldOfViewFrom(x));
}

TEST(PampcOcp, WeightsFollowNamesAndExponentialScaling) {
  Ocp ocp;
  PampcWeights<double> w;
  w.Q_pos_xy = 11; w.Q_pos_z = 12; w.Q_attitude = 13; w.Q_velocity = 14;
  w.R_thrust = 2; w.R_pitchroll = 3; w.R_yaw = 4;
  w.state_cost_exponential = 0.5;
  w.perception_cost_exponential = 2.0;
  w.terminal_state_scale = 10;
  ASSERT_EQ(Status(ocp.setWeights(w)), Status::kOk);
  ASSERT_EQ(ocp.setHorizon(8, 0.2), Status::kOk);
  PoiSet<double, 2> poi;
  poi.count = 1;
  poi.position_w[0].setZero();
  poi.velocity_w[0].setZero();
  poi.weight[0] = 1.0;
  ASSERT_EQ(Status(ocp.setPoi(3, poi)), Status::kOk);
  Vec<double, Ocp::kNy> wt;
  ocp.stageWeight(3, wt);
  const double ks = std::exp(-0.5 * 0.6), kp = std::exp(-2.0 * 0.6);
  const double expected_state[9] = {11, 11, 12, 13, 13, 13, 14, 14, 14};
  for (int r = 0; r < 9; ++r) EXPECT_NEAR(wt[r], expected_state[r] * ks, 1e-12);
  EXPECT_NEAR(wt[Ocp::rowPoiPosition(0)], w.Q_perception * kp, 1e-12);
  EXPECT_NEAR(wt[Ocp::rowPoiVelocity(0)], w.Q_perception_velocity * kp, 1e-12);
  EXPECT_DOUBLE_EQ(wt[Ocp::kRowInput + 0], 2);
  EXPECT_DOUBLE_EQ(wt[Ocp::kRowInput + 1], 3);
  EXPECT_DOUBLE_EQ(wt[Ocp::kRowInput + 2], 3);
  EXPECT_DOUBLE_EQ(wt[Ocp::kRowInput + 3], 4);
  Vec<double, Ocp::kNyN> wn;
  ocp.terminalWeight(wn);
  for (int r = 0; r < 9; ++r) EXPECT_NEAR(wn[r], 10 * expected_state[r] * std::exp(-0.5 * 1.6), 1e-12);
}

TEST(PampcOcp, SetHorizonRefusesBadValuesAndKeepsTheOldOne) {
  Ocp ocp;
  ASSERT_EQ(ocp.setHorizon(5, 0.1), Status::kOk);
  EXPECT_EQ(ocp.setHorizon(0, 0.1), Status::kInvalidArgument);
  EXPECT_EQ(ocp.setHorizon(-3, 0.1), Status::kInvalidArgument);
  EXPECT_EQ(ocp.setHorizon(Ocp::kNmax + 1, 0.1), Status::kInvalidArgument);
  EXPECT_EQ(ocp.setHorizon(5, 0.0), Status::kInvalidArgument);
  EXPECT_EQ(ocp.setHorizon(5, -0.1), Status::kInvalidArgument);
  EXPECT_NE(ocp.setHorizon(5, std::nan("")), Status::kOk);
  EXPECT_NE(ocp.setHorizon(5, INFINITY), Status::kOk);
  EXPECT_EQ(ocp.horizonNodes(), 5);
  EXPECT_DOUBLE_EQ(ocp.dt(), 0.1);
  EXPECT_EQ(ocp.setHorizon(Ocp::kNmax, 0.05), Status::kOk);
  EXPECT_EQ(ocp.horizonNodes(), Ocp::kNmax);
}

TEST(PampcOcp, SettersRefuseNonFiniteOrInconsistentValuesAndStayFinite) {
  Ocp ocp;
  PampcWeights<double> w;
  w.Q_attitude = std::nan("");
  EXPECT_EQ(Status(ocp.setWeights(w)), Status::kNonFiniteInput);
  w = PampcWeights<double>();
  w.R_yaw = -1;
  EXPECT_EQ(Status(ocp.setWeights(w)), Status::kInvalidArgument);
  w = PampcWeights<double>();
  w.state_cost_exponential = -1e6;  // exp overflow along the horizon
  EXPECT_NE(Status(ocp.setWeights(w)), Status::kOk);
  EXPECT_DOUBLE_EQ(ocp.weights().state_cost_exponential, 0.0);
  PampcBounds<double> b;
  b.min_thrust = 20;
  b.max_thrust = 10;
  EXPECT_EQ(Status(ocp.setBounds(b)), Status::kInvalidArgument);
  b = PampcBounds<double>();
  b.max_velocity = INFINITY;
  EXPECT_EQ(Status(ocp.setBounds(b)), Status::kNonFiniteInput);
  PampcCamera<double> c;
  c.q_B_C = Vec4<double>(1, 1, 0, 0);
  EXPECT_NE(Status(ocp.setCamera(c)), Status::kOk);
  c = PampcCamera<double>();
  c.min_depth_m = 0;
  EXPECT_NE(Status(ocp.setCamera(c)), Status::kOk);
  NodeReference<double> ref;  // zero quaternion
  EXPECT_NE(Status(ocp.setReference(0, ref)), Status::kOk);
  ref.x_ref.segment<4>(sx::kQuat) = quat::identity<double>();
  ref.x_ref[0] = std::nan("");
  EXPECT_EQ(Status(ocp.setReference(0, ref)), Status::kNonFiniteInput);
  EXPECT_EQ(Status(ocp.setReference(Ocp::kNmax + 1, NodeReference<double>())), Status::kInvalidArgument);
  PoiSet<double, 2> poi;
  poi.count = 3;
  EXPECT_EQ(Status(ocp.setPoi(0, poi)), Status::kInvalidArgument);
  poi.count = 1;
  poi.position_w[0] = Vec3<double>(0, std::nan(""), 0);
  poi.velocity_w[0].setZero();
  poi.weight[0] = 1;
  EXPECT_EQ(Status(ocp.setPoi(0, poi)), Status::kNonFiniteInput);
  EXPECT_EQ(Status(ocp.setPoi(Ocp::kNmax, poi)), Status::kInvalidArgument);
  EXPECT_TRUE(ocp.isFinite());
  // everything the solver reads is still finite and consistent
  Vec<double, Ocp::kNy> r, wt;
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  ocp.stageResidual(0, hoverState(), Input(9.81, 0, 0, 0), r, jx, ju);
  ocp.stageWeight(0, wt);
  EXPECT_TRUE(r.allFinite() && jx.allFinite() && ju.allFinite() && wt.allFinite());
  Vec<double, kNu> lb, ub;
  ocp.inputBounds(0, lb, ub);
  EXPECT_TRUE((lb.array() <= ub.array()).all());
}

TEST(PampcOcp, BoundsComeFromPampcBounds) {
  Ocp ocp;
  PampcBounds<double> b;
  b.min_thrust = 1; b.max_thrust = 15; b.max_bodyrate_xy = 4; b.max_bodyrate_z = 1.5;
  b.max_velocity = 3; b.velocity_slack_weight = 77;
  ASSERT_EQ(Status(ocp.setBounds(b)), Status::kOk);
  Vec<double, kNu> lb, ub;
  ocp.inputBounds(2, lb, ub);
  EXPECT_EQ(lb, Vec4<double>(1, -4, -4, -1.5));
  EXPECT_EQ(ub, Vec4<double>(15, 4, 4, 1.5));
  Vec3<double> slb, sub, rho;
  ocp.softStateBounds(0, slb, sub);
  ocp.softStatePenalty(rho);
  for (int k = 0; k < Ocp::kNsb; ++k) {
    EXPECT_EQ(ocp.softStateIndex(k), sx::kVel + k);
    EXPECT_EQ(slb[k], -3);
    EXPECT_EQ(sub[k], 3);
    EXPECT_EQ(rho[k], 77);
  }
}

TEST(PampcOcp, NormaliseStateRenormalisesTheQuaternion) {
  Ocp ocp;
  State x = hoverState(Vec3<double>(1, 2, 3));
  x.segment<4>(sx::kQuat) = Vec4<double>(0.9, 0.1, -0.2, 0.3) * 1.7;
  const Vec4<double> dir = x.segment<4>(sx::kQuat).normalized();
  ocp.normaliseState(x);
  EXPECT_NEAR(x.segment<4>(sx::kQuat).norm(), 1.0, 1e-12);
  EXPECT_LT((x.segment<4>(sx::kQuat) - dir).norm(), 1e-12);
  EXPECT_EQ(x.segment<3>(sx::kPos), Vec3<double>(1, 2, 3));
}

TEST(PampcOcp, ResidualEvaluationsAllocateNothing) {
  Rng rng(9);
  Ocp ocp;
  randomise(ocp, rng);
  const State x = randomState(rng);
  const Input u = randomInput(rng);
  Vec<double, Ocp::kNy> r, w;
  Mat<double, Ocp::kNy, kNx> jx;
  Mat<double, Ocp::kNy, kNu> ju;
  Vec<double, Ocp::kNyN> rn, wn;
  Mat<double, Ocp::kNyN, kNx> jn;
  double sink = 0;
  PoiSet<double, 2> poi = ocp.poi(0);
  test::AllocationScope scope;
  for (int k = 0; k < 10000; ++k) {
    const int i = k % Ocp::kNmax;
    if (k % 100 == 0) (void)ocp.setPoi(i, poi);
    ocp.stageResidual(i, x, u, r, jx, ju);
    ocp.stageWeight(i, w);
    ocp.terminalResidual(x, rn, jn);
    ocp.terminalWeight(wn);
    sink += r[0] + jx(0, 0) + ju(0, 0) + w[0] + rn[0] + jn(0, 0) + wn[0];
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

// The setters apply the range tables of pampc_param_ranges.hpp (the same entries as the
// controller's validate() and the board file): for every entry, a value one step outside is
// refused with the entry's message and the old value kept; one step inside is not refused for
// that range (a relation, e.g. the principal point against the margin, may refuse it).
template <typename S, typename Params, typename Slot, typename Set, typename Get>
void expectSetterEnforces(const ValueRange* begin, const ValueRange* end, Slot slot, Set set, Get get) {
  for (const ValueRange* r = begin; r != end; ++r) {
    const test::RangeProbe<S> values = test::probe<S>(*r);
    for (S v : values.outside) {
      Params params;
      *slot(params, r->key) = v;
      const OcpSetResult res = set(params);
      EXPECT_EQ(res.status, Status::kInvalidArgument) << r->key << " = " << v;
      EXPECT_EQ(res.why, r->message) << r->key << " = " << v;
      Params now = get();
      EXPECT_NE(*slot(now, r->key), v) << r->key << ": the refused value was kept";
    }
    for (S v : values.inside) {
      Params params;
      *slot(params, r->key) = v;
      const OcpSetResult res = set(params);
      EXPECT_NE(res.why, r->message) << r->key << " = " << v << " is inside " << r->must;
    }
  }
}

template <typename S>
void expectSettersEnforceTheRangeTables() {
  PampcOcp<S, 40, 2> ocp;
  expectSetterEnforces<S, PampcWeights<S>>(
      std::begin(kWeightRanges), std::end(kWeightRanges), &detail::weightSlot<S>,
      [&](const PampcWeights<S>& w) { return ocp.setWeights(w); }, [&] { return ocp.weights(); });
  expectSetterEnforces<S, PampcBounds<S>>(
      std::begin(kBoundRanges), std::end(kBoundRanges), &detail::boundSlot<S>,
      [&](const PampcBounds<S>& b) { return ocp.setBounds(b); }, [&] { return ocp.bounds(); });
  expectSetterEnforces<S, PampcCamera<S>>(
      std::begin(kCameraRanges), std::end(kCameraRanges), &detail::cameraSlot<S>,
      [&](const PampcCamera<S>& c) { return ocp.setCamera(c); }, [&] { return ocp.camera(); });
  const ValueRange& substeps = kOcpSettingRanges[0];
  EXPECT_STREQ(substeps.key, "integrator_substeps");
  for (S v : test::probe<S>(substeps).outside) {
    if (v != std::floor(v)) continue;  // an int argument
    const OcpSetResult res = ocp.setIntegratorSubsteps(static_cast<int>(v));
    EXPECT_EQ(res.status, Status::kInvalidArgument) << v;
    EXPECT_EQ(res.why, substeps.message);
  }
  for (S v : test::probe<S>(substeps).inside)
    EXPECT_EQ(Status(ocp.setIntegratorSubsteps(static_cast<int>(v))), Status::kOk) << v;
}

TEST(PampcOcp, SettersEnforceEveryRangeEntryJustOutsideAndJustInside) {
  expectSettersEnforceTheRangeTables<double>();
  expectSettersEnforceTheRangeTables<float>();
}

}  // namespace
}  // namespace pampc
