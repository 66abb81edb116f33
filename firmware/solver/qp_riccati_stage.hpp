// Building blocks of the stage-wise Riccati recursion shared by the QP methods
// (riccati_qp.hpp: active set; qp_interior_point.hpp: fallback interior point).
//
// One backward step eliminates (du_i) from the cost-to-go of stage i (NX states, NU inputs;
// A NX x NX, B NX x NU, b NX the shooting gap, Q NX x NX, S NU x NX, R NU x NU, q NX, r NU):
//   V_{i+1}(x) = 1/2 x' P x + p' x          (P = P_{i+1}: NX x NX, p = p_{i+1}: NX)
//   H = R + dR + B'PB  (NU x NU),  G = S + B'PA  (NU x NX),  g = r + B'(P b + p)  (NU)
//   Qt = Q + dQ + A'PA  (NX x NX),  qt = q + A'(P b + p)  (NX)
// Inputs marked "fixed" take a given value v (active bound): their rows and columns of H are
// replaced by the identity and their right-hand side by v, so one fixed-size Cholesky serves
// every working set. The stage then returns du = K x + k and the new V_i = (P_i, p_i):
//   L L' = H_masked,  Y = L^{-1} G_masked (NU x NX),  y = L^{-1} g_masked (NU)
//   K = -L^{-T} Y (NU x NX),  k = -L^{-T} y (NU)
//   P_i = Qt - Y'Y  (its lower triangle is computed and mirrored, so P_i is exactly symmetric)
//   p_i = qt + G' k
// Everything here works on fixed-size Eigen objects and allocates nothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "firmware/common/flatten.hpp"
#include "firmware/common/types.hpp"
#include "firmware/model/dynamics_structure_kind.hpp"

namespace pampc {
namespace qp_detail {

// f(std::integral_constant<int, i>) for i = Begin .. End-1, unrolled at compile time (the
// triangular loops below otherwise stay loops with runtime bounds).
template <int Begin, int End, typename F>
inline void staticFor(F&& f) {
  if constexpr (Begin < End) {
    f(std::integral_constant<int, Begin>{});
    staticFor<Begin + 1, End>(f);
  }
}

// In-place lower Cholesky a = L L' of a small symmetric N x N block (only the lower triangle
// is read; on success a holds L, its strict upper triangle zeroed), column by column:
//   L_jj = sqrt(a_jj - sum_{k<j} L_jk^2),  L_ij = (a_ij - sum_{k<j} L_ik L_jk) / L_jj  (i > j)
// Fails (returns false) on a pivot that is not clearly positive relative to the diagonal entry
// it came from, or not finite: the caller maps that to Status::kNotPositiveDefinite.
template <typename S, int N>
bool choleskyLower(Mat<S, N, N>& a) {
  const S rel_eps = S(16) * std::numeric_limits<S>::epsilon();
  bool ok = true;
  staticFor<0, N>([&](auto j_) {
    constexpr int j = decltype(j_)::value;
    if (!ok) return;
    const S diag_scale = std::abs(a(j, j));
    S pivot = a(j, j);  // a_jj - sum_{k<j} L_jk^2
    staticFor<0, j>([&](auto k_) {
      constexpr int k = decltype(k_)::value;
      pivot -= a(j, k) * a(j, k);
    });
    if (!(pivot > rel_eps * diag_scale) || !std::isfinite(pivot)) {  // also rejects NaN
      ok = false;
      return;
    }
    const S l_jj = std::sqrt(pivot);
    a(j, j) = l_jj;
    const S inv_l_jj = S(1) / l_jj;
    staticFor<j + 1, N>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      S l_ij = a(i, j);  // a_ij - sum_{k<j} L_ik L_jk, then / L_jj
      staticFor<0, j>([&](auto k_) {
        constexpr int k = decltype(k_)::value;
        l_ij -= a(i, k) * a(j, k);
      });
      a(i, j) = l_ij * inv_l_jj;
    });
  });
  if (!ok) return false;
  staticFor<1, N>([&](auto j_) {
    constexpr int j = decltype(j_)::value;
    staticFor<0, j>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      a(i, j) = S(0);
    });
  });
  return true;
}

// X := L^{-1} X (l: N x N lower triangular from choleskyLower, x: N x M), column by column:
//   x_i := (x_i - sum_{k<i} l_ik x_k) / l_ii  for i = 0 .. N-1
template <typename S, int N, int M>
void forwardSubstitute(const Mat<S, N, N>& l, Mat<S, N, M>& x) {
  for (int c = 0; c < M; ++c) {
    for (int i = 0; i < N; ++i) {
      S x_i = x(i, c);
      for (int k = 0; k < i; ++k) x_i -= l(i, k) * x(k, c);
      x(i, c) = x_i / l(i, i);
    }
  }
}

// X := L^{-T} X (l: N x N lower triangular, x: N x M), column by column:
//   x_i := (x_i - sum_{k>i} l_ki x_k) / l_ii  for i = N-1 .. 0
template <typename S, int N, int M>
void backwardSubstituteTransposed(const Mat<S, N, N>& l, Mat<S, N, M>& x) {
  for (int c = 0; c < M; ++c) {
    for (int i = N - 1; i >= 0; --i) {
      S x_i = x(i, c);
      for (int k = i + 1; k < N; ++k) x_i -= l(k, i) * x(k, c);
      x(i, c) = x_i / l(i, i);
    }
  }
}

// The strict upper triangle of m (N x N) := its lower triangle: m_cr = m_rc for r > c.
template <typename S, int N>
void mirrorLower(Mat<S, N, N>& m) {
  staticFor<0, N>([&](auto c_) {
    constexpr int c = decltype(c_)::value;
    staticFor<c + 1, N>([&](auto r_) {
      constexpr int r = decltype(r_)::value;
      m(c, r) = m(r, c);
    });
  });
}

// Row-major storage for the NU x NX blocks (G, Y, K): a row (one input against all states) is
// contiguous, so the row operations of the substitutions and of Y'Y vectorise, and G' and Y'
// are plain column-major views. (Eigen requires column storage for a single column.)
template <typename S, int Rows, int Cols>
using RowMat =
    Eigen::Matrix<S, Rows, Cols, (Cols == 1 && Rows != 1) ? Eigen::ColMajor : Eigen::RowMajor>;

// out.col(OC + j) = p * x.col(XC + j) for j < NC (p: N x N, x: N x MX, out: N x MO), as sums
// of p's columns scaled by x(k, .): out_:,j = sum_k p_:,k x_k,j. One broadcast per entry of x
// and whole packets down each column (Eigen's lazy product re-broadcasts for every packet of
// the result).
template <typename S, int N, int NC, int XC, int OC, int MX, int MO>
void multiplyColumns(const Mat<S, N, N>& p, const Mat<S, N, MX>& x, Mat<S, N, MO>& out) {
  static_assert(XC + NC <= MX && OC + NC <= MO, "column range out of the matrices");
  using Col = Eigen::Array<S, N, 1>;
  for (int j = 0; j < NC; ++j) {
    Col out_col = p.col(0).array() * x(0, XC + j);  // N: sum_k p_:,k x_k,j so far
    for (int k = 1; k < N; ++k) out_col += p.col(k).array() * x(k, XC + j);
    out.col(OC + j) = out_col.matrix();
  }
}

// The lower triangle of p -= Y'Y (y: NU x NX row-major, so column r of Y' is contiguous;
// p: NX x NX): for column c, p_r,c -= sum_k Y_k,r Y_k,c, from row c rounded down to even
// (whole double packets; the one entry above the diagonal this adds is overwritten when the
// caller mirrors the lower triangle).
template <typename S, int NX, int NU, int C = 0>
void subtractGramLower(const RowMat<S, NU, NX>& y, Mat<S, NX, NX>& p) {
  if constexpr (C < NX) {
    constexpr int R0 = C - C % 2;  // first row of column C that is updated
    constexpr int RN = NX - R0;    // rows updated
    using Seg = Eigen::Array<S, RN, 1>;
    using ConstRow = Eigen::Map<const Seg, Eigen::Unaligned>;
    Seg gram_col = ConstRow(y.data() + R0) * y(0, C);  // RN: (Y'Y)_{R0.., C} so far
    for (int k = 1; k < NU; ++k) gram_col += ConstRow(y.data() + k * NX + R0) * y(k, C);
    p.col(C).template segment<RN>(R0).array() -= gram_col;
    subtractGramLower<S, NX, NU, C + 1>(y, p);
  }
}

// Columns col0 .. col0+W-1 of y := L^{-1} src and kgain := -L^{-T} y, for row-major N x M
// blocks (src may be y), in the operation order of forwardSubstitute /
// backwardSubstituteTransposed:
//   y_i = (src_i - sum_{k<i} l_ik y_k) / l_ii,  kgain_i = (-y_i - sum_{k>i} l_ki kgain_k) / l_ii
// The columns are taken W at a time (contiguous in every row, one SIMD register): the chunk
// stays in registers and every operation is a packet operation with the entry of L broadcast
// once (l_bcast).
template <typename S, int N, int M, int W>
inline void solveGainsChunk(const Eigen::Array<S, W, 1> (&l_bcast)[N][N], int col0,
                            const RowMat<S, N, M>& src, RowMat<S, N, M>& y,
                            RowMat<S, N, M>& kgain) {
  using Chunk = Eigen::Array<S, W, 1>;
  using Row = Eigen::Map<Chunk, Eigen::Unaligned>;
  using ConstRow = Eigen::Map<const Chunk, Eigen::Unaligned>;
  Chunk rows[N];  // N x W: the chunk's rows, y's and then kgain's
  for (int i = 0; i < N; ++i) {
    rows[i] = ConstRow(src.data() + i * M + col0);
    for (int k = 0; k < i; ++k) rows[i] -= l_bcast[i][k] * rows[k];
    rows[i] /= l_bcast[i][i];
    Row(y.data() + i * M + col0) = rows[i];
  }
  for (int i = N - 1; i >= 0; --i) {
    rows[i] = -rows[i];
    for (int k = i + 1; k < N; ++k) rows[i] -= l_bcast[k][i] * rows[k];
    rows[i] /= l_bcast[i][i];
    Row(kgain.data() + i * M + col0) = rows[i];
  }
}
// l_bcast[i][j] = l(i, j) in every one of the W lanes, lower triangle only (l: N x N).
template <typename S, int N, int M, int W>
inline void broadcastLower(const Mat<S, N, N>& l, Eigen::Array<S, W, 1> (&l_bcast)[N][N]) {
  for (int j = 0; j < N; ++j)
    for (int i = j; i < N; ++i) l_bcast[i][j] = Eigen::Array<S, W, 1>::Constant(l(i, j));
}
// y := L^{-1} src, kgain := -L^{-T} y (l: N x N lower triangular; src, y, kgain: N x M
// row-major; src may be y): whole chunks of one register's width, then one narrower chunk.
template <typename S, int N, int M>
void solveGains(const Mat<S, N, N>& l, const RowMat<S, N, M>& src, RowMat<S, N, M>& y,
                RowMat<S, N, M>& kgain) {
  constexpr int kLanes = 16 / int(sizeof(S)) > 0 ? 16 / int(sizeof(S)) : 1;  // 16-byte regs
  constexpr int kFull = M / kLanes * kLanes;  // columns in whole chunks; the rest: one chunk
  if constexpr (kFull > 0) {
    Eigen::Array<S, kLanes, 1> l_bcast[N][N];  // N x N x kLanes: l, broadcast once
    broadcastLower<S, N, M, kLanes>(l, l_bcast);
    for (int col0 = 0; col0 < kFull; col0 += kLanes)
      solveGainsChunk<S, N, M, kLanes>(l_bcast, col0, src, y, kgain);
  }
  if constexpr (kFull < M) {
    constexpr int kTail = M - kFull;
    Eigen::Array<S, kTail, 1> l_bcast[N][N];  // N x N x kTail
    broadcastLower<S, N, M, kTail>(l, l_bcast);
    solveGainsChunk<S, N, M, kTail>(l_bcast, kFull, src, y, kgain);
  }
}

// What one backward step keeps for the forward pass, the multipliers and re-solves.
template <typename S, int NX, int NU>
struct RiccatiStage {
  Mat<S, NU, NU> H;     // NU x NU: R + dR + B'PB (unmasked: multipliers of fixed inputs need it)
  RowMat<S, NU, NX> G;  // NU x NX: S + B'PA (unmasked)
  Vec<S, NU> g;         // NU: r + B'(P b + p) (unmasked)
  Mat<S, NU, NU> L;     // NU x NU: lower Cholesky factor of the masked H, L L' = H_masked
  RowMat<S, NU, NX> K;  // NU x NX: feedback gain -L^{-T} L^{-1} G_masked: du = K dx + k
  Vec<S, NU> k;         // NU: feedforward -L^{-T} L^{-1} g_masked
};

// Fixed-input description for one stage: fixed[j] != 0 -> du_j = value[j].
template <typename S, int NU>
struct StageFixing {
  const std::int8_t* fixed;  // NU flags, or nullptr for none fixed
  const Vec<S, NU>* value;   // NU values (read only where fixed)
};

// The products of a backward step that involve A, for the two patterns of ocp_qp.hpp's
// dynamics_structure. kQuadrotor (x = [p, q, v], see dynamics_structure.hpp):
//   A = [I Apq D; 0 Aqq 0; 0 Avq I], D diagonal (dt), i.e. A e_p = e_p, A e_v = D e_p + e_v:
// only the 4 attitude columns Aq = A[:, q] are dense. Then
//   P A   = [P_:p, P Aq, P_:p D + P_:v]: only PAq = P Aq (NX x 4) is formed  (400 instead of
//           1000 mult.)
//   A'M   : rows p = M_p:, rows v = D M_p: + M_v:, rows q = Aq' M
//   A'P A : lower triangle from P and PAq (the q-p block is PAq_p:', the rest of rows p and v
//           as above), only the q-q block Aq' PAq is a product (10 dots instead of 1000 mult.)
// The quadrotor layout of firmware/common/state_layout.hpp, restated so that QP code does not
// depend on the model (sqp_rti.hpp static_asserts that the two agree).
struct QuadrotorLayout {
  static constexpr int kNx = 10, kNu = 4;
  static constexpr int kPos = 0, kQuat = 3, kVel = 7;
};

template <typename S, int NX, int NU, bool kQuad>
struct StageProductsWithA;

// Generic A: P A in full.
template <typename S, int NX, int NU>
struct StageProductsWithA<S, NX, NU, false> {
  using PaMat = Mat<S, NX, NX>;  // NX x NX: the part of P A that is computed, all of it
  // out = P A (P, A: NX x NX).
  static void PA(const Mat<S, NX, NX>& P, const Mat<S, NX, NX>& A, PaMat& out) {
    multiplyColumns<S, NX, NX, 0, 0>(P, A, out);
  }
  // out = A'(P A) + Q + diag(dQ) (the caller uses the lower triangle).
  static void valueHessian(const Mat<S, NX, NX>& A, const Mat<S, NX, NX>& /*P*/, const PaMat& PA,
                           const Mat<S, NX, NX>& Q, const Vec<S, NX>& dQ, Mat<S, NX, NX>& out) {
    out.noalias() = A.transpose() * PA;
    out += Q;
    out.diagonal() += dQ;
  }
  // out = Mx' A + C = (A' Mx)' + C (Mx: NX x M, C and out: M x NX).
  template <int M>
  static void MtAPlus(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, const Mat<S, M, NX>& C,
                      RowMat<S, M, NX>& out) {
    out.noalias() = Mx.transpose() * A;
    out += C;
  }
  // out = A' v (v, out: NX).
  static void Atv(const Mat<S, NX, NX>& A, const Vec<S, NX>& v, Vec<S, NX>& out) {
    out.noalias() = A.transpose() * v;
  }
};

template <typename S, int NX, int NU>
struct StageProductsWithA<S, NX, NU, true> {
  using L = QuadrotorLayout;
  static_assert(NX == L::kNx && NU == L::kNu, "the quadrotor pattern needs the quadrotor layout");
  static constexpr int kP = L::kPos, kQ = L::kQuat, kV = L::kVel;  // state offsets
  // Only PAq = P Aq is a product: the other columns of P A are P_:p and P_:p D + P_:v.
  using PaMat = Mat<S, NX, 4>;  // NX x 4: P A[:, q], the attitude columns of P A
  // 3: the diagonal of D = A[p, v] (dt).
  static Vec3<S> dtDiagonal(const Mat<S, NX, NX>& A) {
    return Vec3<S>(A(kP, kV), A(kP + 1, kV + 1), A(kP + 2, kV + 2));
  }
  // PAq = P A[:, q] (P, A: NX x NX; PAq: NX x 4).
  static void PA(const Mat<S, NX, NX>& P, const Mat<S, NX, NX>& A, PaMat& PAq) {
    multiplyColumns<S, NX, 4, kQ, 0>(P, A, PAq);
  }
  // The lower triangle of out = A'(P A) + Q + diag(dQ) (NX x NX), block by block (P
  // symmetric; the upper triangle is left as it was), with d = dtDiagonal(A). Same operation
  // order as the full product it replaces:
  //   col p_c: rows p P_pc, rows q PAq(c, :)' (= Aq' P e_c), rows v d .* P_pc + P_vc
  //   col q_j: rows q Aq' PAq_j, rows v d .* PAq_pj + PAq_vj
  //   col v_i: rows v d_m (P_{p_m p_i} d_i + P_{p_m v_i}) + (P_{v_m p_i} d_i + P_{v_m v_i})
  static void valueHessian(const Mat<S, NX, NX>& A, const Mat<S, NX, NX>& P, const PaMat& PAq,
                           const Mat<S, NX, NX>& Q, const Vec<S, NX>& dQ, Mat<S, NX, NX>& out) {
    const Vec3<S> d = dtDiagonal(A);  // 3: diag(D)
    staticFor<0, 3>([&](auto c_) {
      constexpr int c = decltype(c_)::value;
      staticFor<c, 3>([&](auto r_) {
        constexpr int r = decltype(r_)::value;
        out(kP + r, kP + c) = P(kP + r, kP + c) + Q(kP + r, kP + c);
      });
      staticFor<0, 4>([&](auto j_) {
        constexpr int j = decltype(j_)::value;
        out(kQ + j, kP + c) = PAq(kP + c, j) + Q(kQ + j, kP + c);
      });
      staticFor<0, 3>([&](auto i_) {
        constexpr int i = decltype(i_)::value;
        out(kV + i, kP + c) = (d(i) * P(kP + i, kP + c) + P(kV + i, kP + c)) + Q(kV + i, kP + c);
      });
    });
    staticFor<0, 4>([&](auto j_) {
      constexpr int j = decltype(j_)::value;
      staticFor<j, 4>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(kQ + m, kQ + j) = A.col(kQ + m).dot(PAq.col(j)) + Q(kQ + m, kQ + j);
      });
      staticFor<0, 3>([&](auto i_) {
        constexpr int i = decltype(i_)::value;
        out(kV + i, kQ + j) = (d(i) * PAq(kP + i, j) + PAq(kV + i, j)) + Q(kV + i, kQ + j);
      });
    });
    staticFor<0, 3>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      staticFor<i, 3>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(kV + m, kV + i) = (d(m) * (P(kP + m, kP + i) * d(i) + P(kP + m, kV + i)) +
                               (P(kV + m, kP + i) * d(i) + P(kV + m, kV + i))) +
                              Q(kV + m, kV + i);
      });
    });
    out.diagonal() += dQ;
  }
  // out = Mx' A + C = (A' Mx)' + C (Mx: NX x M, C and out: M x NX), one row (contiguous in
  // out) at a time: out_i,p = Mx_p,i + C_i,p;  out_i,v = d .* Mx_p,i + Mx_v,i + C_i,v;
  // out_i,q = Mx_:,i' Aq + C_i,q.
  template <int M>
  static void MtAPlus(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, const Mat<S, M, NX>& C,
                      RowMat<S, M, NX>& out) {
    const Vec3<S> d = dtDiagonal(A);  // 3: diag(D)
    staticFor<0, M>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      staticFor<0, 3>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(i, kP + m) = Mx(kP + m, i) + C(i, kP + m);
        out(i, kV + m) = (d(m) * Mx(kP + m, i) + Mx(kV + m, i)) + C(i, kV + m);
      });
      staticFor<0, 4>([&](auto j_) {
        constexpr int j = decltype(j_)::value;
        out(i, kQ + j) = Mx.col(i).dot(A.col(kQ + j)) + C(i, kQ + j);
      });
    });
  }
  // out = A' v (v, out: NX): rows p v_p, rows q Aq' v, rows v d .* v_p + v_v.
  static void Atv(const Mat<S, NX, NX>& A, const Vec<S, NX>& v, Vec<S, NX>& out) {
    out.template segment<3>(kP) = v.template segment<3>(kP);
    out.template segment<4>(kQ).noalias() = A.template middleCols<4>(kQ).transpose() * v;
    out.template segment<3>(kV) =
        dtDiagonal(A).cwiseProduct(v.template segment<3>(kP)) + v.template segment<3>(kV);
  }
};

// One backward Riccati step (see the file comment): from the stage data (A, B, b, Q, dQ, q, Sx
// = S, R, dR, r) and V_{i+1} = (P_next, p_next), the stage's H, G, g, L, K, k and, if
// want_value, V_i = (P_out, p_out):
//   P_out = Q + dQ + A'P_next A - Y'Y,  p_out = q + A'(P_next b + p_next) + G' k
// dQ / dR are diagonal additions (soft penalties, barrier terms). Q and R must be exactly
// symmetric (RiccatiQpSolver::prepare() checks it; the OCP makes them so): only their lower
// triangles are read. P_next is read in full (the products P B, P b, P Aq), so it must be
// stored whole; P_out is written whole, exactly symmetric (lower triangle mirrored). If
// want_value is false, P_out / p_out are not computed (stage 0, whose state is given). kQuadA:
// A has the quadrotor pattern (StageProductsWithA). Returns false if the masked H is not
// positive definite.
template <typename S, int NX, int NU, bool kQuadA = false>
PAMPC_FLATTEN bool riccatiStep(const Mat<S, NX, NX>& A, const Mat<S, NX, NU>& B, const Vec<S, NX>& b,
                 const Mat<S, NX, NX>& Q, const Vec<S, NX>& dQ, const Vec<S, NX>& q,
                 const Mat<S, NU, NX>& Sx, const Mat<S, NU, NU>& R, const Vec<S, NU>& dR,
                 const Vec<S, NU>& r, const StageFixing<S, NU>& fix, const Mat<S, NX, NX>& P_next,
                 const Vec<S, NX>& p_next, bool want_value, RiccatiStage<S, NX, NU>& stage,
                 Mat<S, NX, NX>& P_out, Vec<S, NX>& p_out) {
  using WithA = StageProductsWithA<S, NX, NU, kQuadA>;
  typename WithA::PaMat PA;  // NX x NX: P_next A (quadrotor A: NX x 4, only P_next A[:, q])
  WithA::PA(P_next, A, PA);
  Mat<S, NX, NU> PB;  // NX x NU: P_next B
  multiplyColumns<S, NX, NU, 0, 0>(P_next, B, PB);
  Vec<S, NX> Pb_plus_p;  // NX: P_next b + p_next, the gradient of V_{i+1} at the gap b
  multiplyColumns<S, NX, 1, 0, 0>(P_next, b, Pb_plus_p);
  Pb_plus_p += p_next;
  // H: the lower triangle (what the Cholesky reads), mirrored.
  staticFor<0, NU>([&](auto j_) {
    constexpr int j = decltype(j_)::value;
    staticFor<j, NU>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      stage.H(i, j) = B.col(i).dot(PB.col(j)) + R(i, j);
      if constexpr (i == j) {
        stage.H(i, i) += dR(i);
      } else {
        stage.H(j, i) = stage.H(i, j);
      }
    });
  });
  WithA::template MtAPlus<NU>(PB, A, Sx, stage.G);  // S + B'PA = S + (PB)'A
  stage.g.noalias() = B.transpose() * Pb_plus_p;
  stage.g += r;

  // Masked system: fixed rows/cols of H -> identity, rows of G -> 0, right-hand side -> the
  // fixed value. Without fixed inputs (the common case) L starts as H and the solve reads G.
  stage.L = stage.H;
  RowMat<S, NU, NX> Y;  // NU x NX: the masked G if any input is fixed, then L^{-1} G_masked
  const RowMat<S, NU, NX>* G_masked = &stage.G;  // NU x NX: G, or Y holding the masked copy
  RowMat<S, NU, 1> y = stage.g;  // NU: g_masked, then L^{-1} g_masked
  if (fix.fixed != nullptr) {
    bool any_fixed = false;
    for (int j = 0; j < NU; ++j) {
      if (fix.fixed[j] == 0) continue;
      any_fixed = true;
      const S value_j = (*fix.value)(j);
      for (int i = 0; i < NU; ++i) {
        if (fix.fixed[i] == 0) y(i) += stage.H(i, j) * value_j;
      }
    }
    if (any_fixed) {
      Y = stage.G;
      G_masked = &Y;
      for (int j = 0; j < NU; ++j) {
        if (fix.fixed[j] == 0) continue;
        stage.L.row(j).setZero();
        stage.L.col(j).setZero();
        stage.L(j, j) = S(1);
        Y.row(j).setZero();
        y(j) = -(*fix.value)(j);
      }
    }
  }
  if (!choleskyLower<S, NU>(stage.L)) return false;

  // Y = L^{-1} G_masked, K = -L^{-T} Y; y = L^{-1} g_masked, k = -L^{-T} y.
  solveGains<S, NU, NX>(stage.L, *G_masked, Y, stage.K);
  RowMat<S, NU, 1> k_solved;  // NU: k, in the RowMat type that solveGains writes
  solveGains<S, NU, 1>(stage.L, y, y, k_solved);
  stage.k = k_solved;

  if (want_value) {
    // Lower triangle of A'PA + Q + dQ - Y'Y, mirrored: exactly symmetric (A'(PA) and the data
    // are symmetric only up to round-off), at about half the work of the full matrix.
    WithA::valueHessian(A, P_next, PA, Q, dQ, P_out);
    subtractGramLower<S, NX, NU>(Y, P_out);
    mirrorLower<S, NX>(P_out);
    WithA::Atv(A, Pb_plus_p, p_out);
    p_out += q;
    p_out.noalias() += stage.G.transpose() * stage.k;
  }
  return true;
}

// True when every entry of v (N) is finite.
template <typename S, int N>
bool allFinite(const Mat<S, N, 1>& v) {
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(v(i))) return false;
  return true;
}

}  // namespace qp_detail
}  // namespace pampc
