// Building blocks of the stage-wise Riccati recursion shared by the QP methods
// (riccati_qp.hpp: active set; qp_interior_point.hpp: fallback interior point).
//
// One backward step eliminates (du_i) from the cost-to-go of stage i:
//   V_{i+1}(x) = 1/2 x' P x + p' x
//   H = R + dR + B'PB,  G = S + B'PA,  g = r + B'(P b + p)
//   Qt = Q + dQ + A'PA,  qt = q + A'(P b + p)
// Inputs marked "fixed" take a given value v (active bound): their rows and columns of H are
// replaced by the identity and their right-hand side by v, so one fixed-size Cholesky serves
// every working set. The stage then returns du = K x + k and the new V_i = (P_i, p_i):
//   P_i = Qt - Y'Y  (Y = L^{-1} G_masked, L L' = H_masked; symmetric by construction)
//   p_i = qt + G' k
// Everything here works on fixed-size Eigen objects and allocates nothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/common/types.hpp"
#include "firmware/solver/dynamics_structure_kind.hpp"

namespace pampc {
namespace qp_detail {

// In-place lower Cholesky of a small symmetric block (only the lower triangle is read).
// Fails (returns false) on a pivot that is not clearly positive relative to the diagonal entry
// it came from, or not finite: the caller maps that to Status::kNotPositiveDefinite.
template <typename S, int N>
bool choleskyLower(Mat<S, N, N>& a) {
  const S rel_eps = S(16) * std::numeric_limits<S>::epsilon();
  for (int j = 0; j < N; ++j) {
    const S diag_scale = std::abs(a(j, j));
    S d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > rel_eps * diag_scale) || !std::isfinite(d)) return false;  // also rejects NaN
    const S ljj = std::sqrt(d);
    a(j, j) = ljj;
    const S inv = S(1) / ljj;
    for (int i = j + 1; i < N; ++i) {
      S v = a(i, j);
      for (int k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v * inv;
    }
  }
  for (int j = 1; j < N; ++j)
    for (int i = 0; i < j; ++i) a(i, j) = S(0);
  return true;
}

// X := L^{-1} X (L lower triangular from choleskyLower).
template <typename S, int N, int M>
void forwardSubstitute(const Mat<S, N, N>& l, Mat<S, N, M>& x) {
  for (int c = 0; c < M; ++c) {
    for (int i = 0; i < N; ++i) {
      S v = x(i, c);
      for (int k = 0; k < i; ++k) v -= l(i, k) * x(k, c);
      x(i, c) = v / l(i, i);
    }
  }
}

// X := L^{-T} X.
template <typename S, int N, int M>
void backwardSubstituteTransposed(const Mat<S, N, N>& l, Mat<S, N, M>& x) {
  for (int c = 0; c < M; ++c) {
    for (int i = N - 1; i >= 0; --i) {
      S v = x(i, c);
      for (int k = i + 1; k < N; ++k) v -= l(k, i) * x(k, c);
      x(i, c) = v / l(i, i);
    }
  }
}

// What one backward step keeps for the forward pass, the multipliers and re-solves.
template <typename S, int NX, int NU>
struct RiccatiStage {
  Mat<S, NU, NU> H;  // R + dR + B'PB (unmasked: multipliers of fixed inputs need it)
  Mat<S, NU, NX> G;  // S + B'PA (unmasked)
  Vec<S, NU> g;      // r + B'(P b + p) (unmasked)
  Mat<S, NU, NU> L;  // Cholesky factor of the masked H
  Mat<S, NU, NX> K;  // feedback gain: du = K dx + k
  Vec<S, NU> k;
};

// Fixed-input description for one stage: fixed[j] != 0 -> du_j = value[j].
template <typename S, int NU>
struct StageFixing {
  const std::int8_t* fixed;  // NU flags
  const Vec<S, NU>* value;   // NU values (read only where fixed)
};

// The products of a backward step that involve A, for the two patterns of ocp_qp.hpp's
// dynamics_structure. kQuadrotor (x = [p, q, v], see dynamics_structure.hpp):
//   A = [I Apq D; 0 Aqq 0; 0 Avq I], D diagonal (dt), i.e. A e_p = e_p, A e_v = D e_p + e_v:
// only the 4 attitude columns Aq = A[:, q] are dense. Then
//   P A   = [P_:p, P Aq, P_:p D + P_:v]                         (400 instead of 1000 mult.)
//   A'M   : rows p = M_p:, rows v = D M_p: + M_v:, rows q = Aq' M
//   A'P A : rows p and v from P A as above, the q-p and q-v blocks by symmetry, only the
//           q-q block Aq' (P Aq) is a product                   (160 instead of 1000)
// The quadrotor layout of firmware/model/state_layout.hpp, restated so that QP code does not
// depend on the model (sqp_rti.hpp static_asserts that the two agree).
struct QuadrotorLayout {
  static constexpr int kNx = 10, kNu = 4;
  static constexpr int kPos = 0, kQuat = 3, kVel = 7;
};

template <typename S, int NX, int NU, bool kQuad>
struct StageProductsWithA;

template <typename S, int NX, int NU>
struct StageProductsWithA<S, NX, NU, false> {
  static void PA(const Mat<S, NX, NX>& P, const Mat<S, NX, NX>& A, Mat<S, NX, NX>& out) {
    out.noalias() = P * A;
  }
  static void AtPA(const Mat<S, NX, NX>& A, const Mat<S, NX, NX>& PA, Mat<S, NX, NX>& out) {
    out.noalias() = A.transpose() * PA;
  }
  template <int M>
  static void MtA(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, Mat<S, M, NX>& out) {
    out.noalias() = Mx.transpose() * A;  // (A' Mx)'
  }
  static void Atv(const Mat<S, NX, NX>& A, const Vec<S, NX>& v, Vec<S, NX>& out) {
    out.noalias() = A.transpose() * v;
  }
};

template <typename S, int NX, int NU>
struct StageProductsWithA<S, NX, NU, true> {
  using L = QuadrotorLayout;
  static_assert(NX == L::kNx && NU == L::kNu, "the quadrotor pattern needs the quadrotor layout");
  static constexpr int P = L::kPos, Q = L::kQuat, V = L::kVel;
  static Vec3<S> d(const Mat<S, NX, NX>& A) {
    return Vec3<S>(A(P, V), A(P + 1, V + 1), A(P + 2, V + 2));
  }
  static void PA(const Mat<S, NX, NX>& Pm, const Mat<S, NX, NX>& A, Mat<S, NX, NX>& out) {
    out.template middleCols<3>(P) = Pm.template middleCols<3>(P);
    out.template middleCols<4>(Q).noalias() = Pm * A.template middleCols<4>(Q);
    out.template middleCols<3>(V) =
        Pm.template middleCols<3>(P) * d(A).asDiagonal() + Pm.template middleCols<3>(V);
  }
  // A' (P A) for symmetric P, from PA = P A.
  static void AtPA(const Mat<S, NX, NX>& A, const Mat<S, NX, NX>& PA, Mat<S, NX, NX>& out) {
    out.template middleRows<3>(P) = PA.template middleRows<3>(P);
    out.template middleRows<3>(V) =
        d(A).asDiagonal() * PA.template middleRows<3>(P) + PA.template middleRows<3>(V);
    out.template block<4, 3>(Q, P) = out.template block<3, 4>(P, Q).transpose();
    out.template block<4, 3>(Q, V) = out.template block<3, 4>(V, Q).transpose();
    out.template block<4, 4>(Q, Q).noalias() =
        A.template middleCols<4>(Q).transpose() * PA.template middleCols<4>(Q);
  }
  // out = Mx' A = (A' Mx)'.
  template <int M>
  static void MtA(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, Mat<S, M, NX>& out) {
    out.template middleCols<3>(P) = Mx.template middleRows<3>(P).transpose();
    out.template middleCols<4>(Q).noalias() = Mx.transpose() * A.template middleCols<4>(Q);
    out.template middleCols<3>(V) =
        (d(A).asDiagonal() * Mx.template middleRows<3>(P) + Mx.template middleRows<3>(V))
            .transpose();
  }
  static void Atv(const Mat<S, NX, NX>& A, const Vec<S, NX>& v, Vec<S, NX>& out) {
    out.template segment<3>(P) = v.template segment<3>(P);
    out.template segment<4>(Q).noalias() = A.template middleCols<4>(Q).transpose() * v;
    out.template segment<3>(V) =
        d(A).cwiseProduct(v.template segment<3>(P)) + v.template segment<3>(V);
  }
};

// One backward Riccati step (see the file comment). dQ / dR are diagonal additions (soft
// penalties, barrier terms). If want_value is false, P_out / p_out are not computed (stage 0,
// whose state is given). Returns false if the masked H is not positive definite.
template <typename S, int NX, int NU, bool kQuadA = false>
bool riccatiStep(const Mat<S, NX, NX>& A, const Mat<S, NX, NU>& B, const Vec<S, NX>& b,
                 const Mat<S, NX, NX>& Q, const Vec<S, NX>& dQ, const Vec<S, NX>& q,
                 const Mat<S, NU, NX>& Sx, const Mat<S, NU, NU>& R, const Vec<S, NU>& dR,
                 const Vec<S, NU>& r, const StageFixing<S, NU>& fix,
                 const Mat<S, NX, NX>& P_next, const Vec<S, NX>& p_next, bool want_value,
                 RiccatiStage<S, NX, NU>& st, Mat<S, NX, NX>& P_out, Vec<S, NX>& p_out) {
  using WithA = StageProductsWithA<S, NX, NU, kQuadA>;
  Mat<S, NX, NX> PA;
  WithA::PA(P_next, A, PA);
  const Mat<S, NX, NU> PB = P_next * B;
  const Vec<S, NX> Pb_p = P_next * b + p_next;
  st.H.noalias() = B.transpose() * PB;
  st.H += R;
  st.H.diagonal() += dR;
  WithA::template MtA<NU>(PB, A, st.G);  // B'PA = (PB)'A
  st.G += Sx;
  st.g.noalias() = B.transpose() * Pb_p;
  st.g += r;

  // Masked system: fixed rows/cols -> identity, right-hand side -> the fixed value.
  Mat<S, NU, NU> Hm = st.H;
  Mat<S, NU, NX> Gm = st.G;
  Vec<S, NU> gm = st.g;
  bool any_fixed = false;
  if (fix.fixed != nullptr) {
    for (int j = 0; j < NU; ++j) {
      if (fix.fixed[j] == 0) continue;
      any_fixed = true;
      const S v = (*fix.value)(j);
      for (int i = 0; i < NU; ++i) {
        if (fix.fixed[i] == 0) gm(i) += st.H(i, j) * v;
      }
    }
    if (any_fixed) {
      for (int j = 0; j < NU; ++j) {
        if (fix.fixed[j] == 0) continue;
        Hm.row(j).setZero();
        Hm.col(j).setZero();
        Hm(j, j) = S(1);
        Gm.row(j).setZero();
        gm(j) = -(*fix.value)(j);
      }
    }
  }
  st.L = Hm;
  if (!choleskyLower<S, NU>(st.L)) return false;

  // Y = L^{-1} [Gm gm]; K = -L^{-T} Y_G, k = -L^{-T} y_g.
  Mat<S, NU, NX> Y = Gm;
  Mat<S, NU, 1> y = gm;
  forwardSubstitute<S, NU, NX>(st.L, Y);
  forwardSubstitute<S, NU, 1>(st.L, y);
  st.K = -Y;
  Mat<S, NU, 1> kk = -y;
  backwardSubstituteTransposed<S, NU, NX>(st.L, st.K);
  backwardSubstituteTransposed<S, NU, 1>(st.L, kk);
  st.k = kk;

  if (want_value) {
    WithA::AtPA(A, PA, P_out);
    P_out += Q;
    P_out.diagonal() += dQ;
    P_out.noalias() -= Y.transpose() * Y;
    // Symmetrise: A'(PA) and the data are symmetric only up to round-off.
    for (int c = 0; c < NX; ++c)
      for (int rr = c + 1; rr < NX; ++rr) {
        const S m = S(0.5) * (P_out(rr, c) + P_out(c, rr));
        P_out(rr, c) = m;
        P_out(c, rr) = m;
      }
    WithA::Atv(A, Pb_p, p_out);
    p_out += q;
    p_out.noalias() += st.G.transpose() * st.k;
  }
  return true;
}

template <typename S, int N>
bool allFinite(const Mat<S, N, 1>& v) {
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(v(i))) return false;
  return true;
}

}  // namespace qp_detail
}  // namespace pampc
