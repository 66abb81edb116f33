// qp_detail::riccatiStep (one backward Riccati step) against the formulas of
// qp_riccati_stage.hpp evaluated directly with dense fixed-size Eigen products and an LDLT,
// for the generic and the quadrotor-structured A, with and without fixed inputs; and the
// cost-to-go Hessian it returns must be exactly symmetric (it is built from one triangle).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include <Eigen/Cholesky>

#include "firmware/solver/qp_riccati_stage.hpp"

namespace pampc {
namespace {

constexpr int kNx = 10;
constexpr int kNu = 4;
using S = double;
using MatXX = Mat<S, kNx, kNx>;
using MatXU = Mat<S, kNx, kNu>;
using MatUX = Mat<S, kNu, kNx>;
using MatUU = Mat<S, kNu, kNu>;
using Vx = Vec<S, kNx>;
using Vu = Vec<S, kNu>;

struct StageCase {
  MatXX A, Q, P;
  MatXU B;
  MatUX Sx;
  MatUU R;
  Vx b, dQ, q, p;
  Vu dR, r, value;
  std::int8_t fixed[kNu] = {0, 0, 0, 0};
};

// Random stage data: [Q S'; S R] PSD with R PD, P_next PSD, A either dense or with the
// quadrotor pattern [I Apq D; 0 Aqq 0; 0 Avq I] (x = [p(3), q(4), v(3)]).
StageCase randomCase(std::mt19937& rng, bool quadrotor_a) {
  std::normal_distribution<S> nd(0.0, 1.0);
  auto fill = [&](auto& m) {
    for (int c = 0; c < m.cols(); ++c)
      for (int r = 0; r < m.rows(); ++r) m(r, c) = nd(rng);
  };
  StageCase s;
  Mat<S, kNx + kNu, kNx + kNu + 2> w;
  fill(w);
  const Mat<S, kNx + kNu, kNx + kNu> h = w * w.transpose() / S(16);
  s.Q = h.topLeftCorner<kNx, kNx>();
  s.Sx = h.bottomLeftCorner<kNu, kNx>();
  s.R = h.bottomRightCorner<kNu, kNu>();
  s.R.diagonal().array() += S(0.1);
  Mat<S, kNx, kNx + 2> wp;
  fill(wp);
  s.P = wp * wp.transpose() / S(12);
  // exactly symmetric inputs, as the OCP produces them
  s.Q = (S(0.5) * (s.Q + s.Q.transpose())).eval();
  s.R = (S(0.5) * (s.R + s.R.transpose())).eval();
  s.P = (S(0.5) * (s.P + s.P.transpose())).eval();
  if (quadrotor_a) {
    s.A.setIdentity();
    for (int c = 3; c < 7; ++c)
      for (int r = 0; r < kNx; ++r) s.A(r, c) = S(0.2) * nd(rng) + (r == c ? S(1) : S(0));
    for (int k = 0; k < 3; ++k) s.A(k, 7 + k) = S(0.1) + S(0.01) * nd(rng);
  } else {
    fill(s.A);
    s.A = (MatXX::Identity() + S(0.3) * s.A).eval();
  }
  fill(s.B);
  fill(s.b);
  fill(s.q);
  fill(s.p);
  fill(s.r);
  fill(s.value);
  s.dQ.setZero();
  s.dQ(2) = S(3);
  s.dR = Vu(S(0.5), S(0), S(0.25), S(0));
  return s;
}

struct Reference {
  MatUU H;
  MatUX G, K;
  Vu g, k;
  MatXX P;
  Vx p;
};

// The step's definition, evaluated plainly: masked system, K = -Hm^{-1} Gm, k = -Hm^{-1} gm,
// P = Qt - Gm' Hm^{-1} Gm (the symmetric part), p = qt + G' k.
Reference reference(const StageCase& s) {
  Reference ref;
  const MatXX PA = s.P * s.A;
  const MatXU PB = s.P * s.B;
  const Vx Pb_p = s.P * s.b + s.p;
  ref.H = s.B.transpose() * PB + s.R;
  ref.H.diagonal() += s.dR;
  ref.G = s.Sx + PB.transpose() * s.A;
  ref.g = s.r + s.B.transpose() * Pb_p;
  MatUU Hm = ref.H;
  MatUX Gm = ref.G;
  Vu gm = ref.g;
  for (int j = 0; j < kNu; ++j) {
    if (!s.fixed[j]) continue;
    for (int i = 0; i < kNu; ++i)
      if (!s.fixed[i]) gm(i) += ref.H(i, j) * s.value(j);
  }
  for (int j = 0; j < kNu; ++j) {
    if (!s.fixed[j]) continue;
    Hm.row(j).setZero();
    Hm.col(j).setZero();
    Hm(j, j) = S(1);
    Gm.row(j).setZero();
    gm(j) = -s.value(j);
  }
  const Eigen::LDLT<MatUU> ldlt(Hm);
  ref.K = -ldlt.solve(Gm);
  ref.k = -ldlt.solve(gm);
  MatXX Qt = s.A.transpose() * PA + s.Q;
  Qt.diagonal() += s.dQ;
  ref.P = Qt + Gm.transpose() * ref.K;
  ref.P = (S(0.5) * (ref.P + ref.P.transpose())).eval();
  ref.p = s.A.transpose() * Pb_p + s.q + ref.G.transpose() * ref.k;
  return ref;
}

template <typename A, typename B>
S relErr(const A& got, const B& want) {
  return (got - want).cwiseAbs().maxCoeff() / (S(1) + want.cwiseAbs().maxCoeff());
}

template <bool kQuad>
void checkStep(std::mt19937& rng, int pattern) {
  StageCase s = randomCase(rng, kQuad);
  // pattern 0: nothing fixed; 1: input 1 fixed; 2: inputs 0 and 3 fixed
  if (pattern == 1) s.fixed[1] = 1;
  if (pattern == 2) s.fixed[0] = s.fixed[3] = 1;
  const qp_detail::StageFixing<S, kNu> fix{s.fixed, &s.value};
  qp_detail::RiccatiStage<S, kNx, kNu> st;
  MatXX P_out;
  Vx p_out;
  ASSERT_TRUE((qp_detail::riccatiStep<S, kNx, kNu, kQuad>(s.A, s.B, s.b, s.Q, s.dQ, s.q, s.Sx,
                                                          s.R, s.dR, s.r, fix, s.P, s.p, true,
                                                          st, P_out, p_out)));
  const Reference ref = reference(s);
  const S tol = 1e-12;
  EXPECT_LT(relErr(st.H, ref.H), tol);
  EXPECT_LT(relErr(st.G, ref.G), tol);
  EXPECT_LT(relErr(st.g, ref.g), tol);
  EXPECT_LT(relErr(st.K, ref.K), tol);
  EXPECT_LT(relErr(st.k, ref.k), tol);
  EXPECT_LT(relErr(P_out, ref.P), tol);
  EXPECT_LT(relErr(p_out, ref.p), tol);
  // Nothing fixed: L is the Cholesky factor of H itself.
  if (pattern == 0) {
    EXPECT_LT(relErr(MatUU(st.L * st.L.transpose()), ref.H), tol);
  }
  // Exactly symmetric, and so is H (the Cholesky reads one triangle, the multipliers rows).
  for (int c = 0; c < kNx; ++c)
    for (int r = c + 1; r < kNx; ++r) ASSERT_EQ(P_out(r, c), P_out(c, r)) << r << "," << c;
  for (int c = 0; c < kNu; ++c)
    for (int r = c + 1; r < kNu; ++r) ASSERT_EQ(st.H(r, c), st.H(c, r)) << r << "," << c;
  // Fixed inputs: zero gain rows and the fixed value.
  for (int j = 0; j < kNu; ++j) {
    if (!s.fixed[j]) continue;
    EXPECT_EQ(st.K.row(j).cwiseAbs().maxCoeff(), S(0));
    EXPECT_NEAR(st.k(j), s.value(j), tol * (S(1) + std::abs(s.value(j))));
  }
}

TEST(RiccatiStage, GenericStepMatchesTheDenseFormulasWithAnExactlySymmetricCostToGo) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) checkStep<false>(rng, trial % 3);
}

TEST(RiccatiStage, QuadrotorStepMatchesTheDenseFormulasWithAnExactlySymmetricCostToGo) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 30; ++trial) checkStep<true>(rng, trial % 3);
}

TEST(RiccatiStage, StageZeroLeavesTheCostToGoUntouched) {
  std::mt19937 rng(13);
  StageCase s = randomCase(rng, true);
  const qp_detail::StageFixing<S, kNu> fix{s.fixed, &s.value};
  qp_detail::RiccatiStage<S, kNx, kNu> st;
  MatXX P_out = MatXX::Constant(S(7));
  Vx p_out = Vx::Constant(S(7));
  ASSERT_TRUE((qp_detail::riccatiStep<S, kNx, kNu, true>(s.A, s.B, s.b, s.Q, s.dQ, s.q, s.Sx, s.R,
                                                         s.dR, s.r, fix, s.P, s.p, false, st,
                                                         P_out, p_out)));
  EXPECT_TRUE((P_out.array() == S(7)).all());
  EXPECT_TRUE((p_out.array() == S(7)).all());
  const Reference ref = reference(s);
  EXPECT_LT(relErr(st.K, ref.K), 1e-12);
  EXPECT_LT(relErr(st.k, ref.k), 1e-12);
}

}  // namespace
}  // namespace pampc
