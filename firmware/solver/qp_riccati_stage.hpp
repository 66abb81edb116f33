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
//   P_i = Qt - Y'Y  (Y = L^{-1} G_masked, L L' = H_masked; its lower triangle is computed
//                    and mirrored, so P_i is exactly symmetric)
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

// In-place lower Cholesky of a small symmetric block (only the lower triangle is read).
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
    S d = a(j, j);
    staticFor<0, j>([&](auto k_) {
      constexpr int k = decltype(k_)::value;
      d -= a(j, k) * a(j, k);
    });
    if (!(d > rel_eps * diag_scale) || !std::isfinite(d)) {  // also rejects NaN
      ok = false;
      return;
    }
    const S ljj = std::sqrt(d);
    a(j, j) = ljj;
    const S inv = S(1) / ljj;
    staticFor<j + 1, N>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      S v = a(i, j);
      staticFor<0, j>([&](auto k_) {
        constexpr int k = decltype(k_)::value;
        v -= a(i, k) * a(j, k);
      });
      a(i, j) = v * inv;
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

// The strict upper triangle of m := its lower triangle.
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

// out.col(OC + j) = p * x.col(XC + j) for j < NC, as sums of p's columns scaled by x(k, .):
// one broadcast per entry of x and whole packets down each column (Eigen's lazy product
// re-broadcasts for every packet of the result).
template <typename S, int N, int NC, int XC, int OC, int MX, int MO>
void multiplyColumns(const Mat<S, N, N>& p, const Mat<S, N, MX>& x, Mat<S, N, MO>& out) {
  static_assert(XC + NC <= MX && OC + NC <= MO, "column range out of the matrices");
  using Col = Eigen::Array<S, N, 1>;
  for (int j = 0; j < NC; ++j) {
    Col acc = p.col(0).array() * x(0, XC + j);
    for (int k = 1; k < N; ++k) acc += p.col(k).array() * x(k, XC + j);
    out.col(OC + j) = acc.matrix();
  }
}

// The lower triangle of p -= Y'Y (Y row-major, so column r of Y' is contiguous): column c
// from row c rounded down to even (whole double packets; the one entry above the diagonal this
// adds is overwritten when the caller mirrors the lower triangle).
template <typename S, int NX, int NU, int C = 0>
void subtractGramLower(const RowMat<S, NU, NX>& y, Mat<S, NX, NX>& p) {
  if constexpr (C < NX) {
    constexpr int R0 = C - C % 2;
    constexpr int RN = NX - R0;
    using Seg = Eigen::Array<S, RN, 1>;
    using ConstRow = Eigen::Map<const Seg, Eigen::Unaligned>;
    Seg acc = ConstRow(y.data() + R0) * y(0, C);
    for (int k = 1; k < NU; ++k) acc += ConstRow(y.data() + k * NX + R0) * y(k, C);
    p.col(C).template segment<RN>(R0).array() -= acc;
    subtractGramLower<S, NX, NU, C + 1>(y, p);
  }
}

// y := L^{-1} src and kgain := -L^{-T} y for row-major N x M blocks (src may be y), in the
// operation order of forwardSubstitute / backwardSubstituteTransposed. The columns are taken
// W at a time (contiguous in every row, one SIMD register): the chunk stays in registers and
// every operation is a packet operation with the entry of L broadcast once (lb).
template <typename S, int N, int M, int W>
inline void solveGainsChunk(const Eigen::Array<S, W, 1> (&lb)[N][N], int c0,
                            const RowMat<S, N, M>& src, RowMat<S, N, M>& y,
                            RowMat<S, N, M>& kgain) {
  using Chunk = Eigen::Array<S, W, 1>;
  using Row = Eigen::Map<Chunk, Eigen::Unaligned>;
  using ConstRow = Eigen::Map<const Chunk, Eigen::Unaligned>;
  Chunk t[N];
  for (int i = 0; i < N; ++i) {
    t[i] = ConstRow(src.data() + i * M + c0);
    for (int k = 0; k < i; ++k) t[i] -= lb[i][k] * t[k];
    t[i] /= lb[i][i];
    Row(y.data() + i * M + c0) = t[i];
  }
  for (int i = N - 1; i >= 0; --i) {
    t[i] = -t[i];
    for (int k = i + 1; k < N; ++k) t[i] -= lb[k][i] * t[k];
    t[i] /= lb[i][i];
    Row(kgain.data() + i * M + c0) = t[i];
  }
}
// lb[i][j] = l(i, j) in every lane, lower triangle only.
template <typename S, int N, int M, int W>
inline void broadcastLower(const Mat<S, N, N>& l, Eigen::Array<S, W, 1> (&lb)[N][N]) {
  for (int j = 0; j < N; ++j)
    for (int i = j; i < N; ++i) lb[i][j] = Eigen::Array<S, W, 1>::Constant(l(i, j));
}
template <typename S, int N, int M>
void solveGains(const Mat<S, N, N>& l, const RowMat<S, N, M>& src, RowMat<S, N, M>& y,
                RowMat<S, N, M>& kgain) {
  constexpr int kW = 16 / int(sizeof(S)) > 0 ? 16 / int(sizeof(S)) : 1;  // 16-byte registers
  constexpr int kFull = M / kW * kW;  // columns in whole chunks; the rest is one narrower chunk
  if constexpr (kFull > 0) {
    Eigen::Array<S, kW, 1> lb[N][N];  // the entries of l, broadcast once
    broadcastLower<S, N, M, kW>(l, lb);
    for (int c0 = 0; c0 < kFull; c0 += kW) solveGainsChunk<S, N, M, kW>(lb, c0, src, y, kgain);
  }
  if constexpr (kFull < M) {
    constexpr int kTail = M - kFull;
    Eigen::Array<S, kTail, 1> lb[N][N];
    broadcastLower<S, N, M, kTail>(l, lb);
    solveGainsChunk<S, N, M, kTail>(lb, kFull, src, y, kgain);
  }
}

// What one backward step keeps for the forward pass, the multipliers and re-solves.
template <typename S, int NX, int NU>
struct RiccatiStage {
  Mat<S, NU, NU> H;     // R + dR + B'PB (unmasked: multipliers of fixed inputs need it)
  RowMat<S, NU, NX> G;  // S + B'PA (unmasked)
  Vec<S, NU> g;         // r + B'(P b + p) (unmasked)
  Mat<S, NU, NU> L;     // Cholesky factor of the masked H
  RowMat<S, NU, NX> K;  // feedback gain: du = K dx + k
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
//   P A   = [P_:p, P Aq, P_:p D + P_:v]: only W = P Aq is formed  (400 instead of 1000 mult.)
//   A'M   : rows p = M_p:, rows v = D M_p: + M_v:, rows q = Aq' M
//   A'P A : lower triangle from P and W (the q-p block is W_p:', the rest of rows p and v as
//           above), only the q-q block Aq' W is a product (10 dots instead of 1000 mult.)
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
  using PaMat = Mat<S, NX, NX>;  // the part of P A that is computed: all of it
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
  // out = Mx' A + C = (A' Mx)' + C.
  template <int M>
  static void MtAPlus(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, const Mat<S, M, NX>& C,
                      RowMat<S, M, NX>& out) {
    out.noalias() = Mx.transpose() * A;
    out += C;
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
  // Only W = P Aq is a product: the other columns of P A are P_:p and P_:p D + P_:v.
  using PaMat = Mat<S, NX, 4>;
  static Vec3<S> d(const Mat<S, NX, NX>& A) {
    return Vec3<S>(A(P, V), A(P + 1, V + 1), A(P + 2, V + 2));
  }
  static void PA(const Mat<S, NX, NX>& Pm, const Mat<S, NX, NX>& A, PaMat& W) {
    multiplyColumns<S, NX, 4, Q, 0>(Pm, A, W);
  }
  // The lower triangle of out = A'(P A) + Q + diag(dQ), block by block (P symmetric; the
  // upper triangle is left as it was). Same operation order as the full product it replaces:
  //   col p_c: rows p P_pc, rows q W(c, :)' (= Aq' P e_c), rows v d .* P_pc + P_vc
  //   col q_j: rows q Aq' W_j, rows v d .* W_pj + W_vj
  //   col v_i: rows v d_m (P_{p_m p_i} d_i + P_{p_m v_i}) + (P_{v_m p_i} d_i + P_{v_m v_i})
  static void valueHessian(const Mat<S, NX, NX>& A, const Mat<S, NX, NX>& Pm, const PaMat& W,
                           const Mat<S, NX, NX>& Qm, const Vec<S, NX>& dQ, Mat<S, NX, NX>& out) {
    const Vec3<S> dd = d(A);
    staticFor<0, 3>([&](auto c_) {
      constexpr int c = decltype(c_)::value;
      staticFor<c, 3>([&](auto r_) {
        constexpr int r = decltype(r_)::value;
        out(P + r, P + c) = Pm(P + r, P + c) + Qm(P + r, P + c);
      });
      staticFor<0, 4>([&](auto j_) {
        constexpr int j = decltype(j_)::value;
        out(Q + j, P + c) = W(P + c, j) + Qm(Q + j, P + c);
      });
      staticFor<0, 3>([&](auto i_) {
        constexpr int i = decltype(i_)::value;
        out(V + i, P + c) = (dd(i) * Pm(P + i, P + c) + Pm(V + i, P + c)) + Qm(V + i, P + c);
      });
    });
    staticFor<0, 4>([&](auto j_) {
      constexpr int j = decltype(j_)::value;
      staticFor<j, 4>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(Q + m, Q + j) = A.col(Q + m).dot(W.col(j)) + Qm(Q + m, Q + j);
      });
      staticFor<0, 3>([&](auto i_) {
        constexpr int i = decltype(i_)::value;
        out(V + i, Q + j) = (dd(i) * W(P + i, j) + W(V + i, j)) + Qm(V + i, Q + j);
      });
    });
    staticFor<0, 3>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      staticFor<i, 3>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(V + m, V + i) = (dd(m) * (Pm(P + m, P + i) * dd(i) + Pm(P + m, V + i)) +
                             (Pm(V + m, P + i) * dd(i) + Pm(V + m, V + i))) +
                            Qm(V + m, V + i);
      });
    });
    out.diagonal() += dQ;
  }
  // out = Mx' A + C = (A' Mx)' + C, one row (contiguous in out) at a time.
  template <int M>
  static void MtAPlus(const Mat<S, NX, M>& Mx, const Mat<S, NX, NX>& A, const Mat<S, M, NX>& C,
                      RowMat<S, M, NX>& out) {
    const Vec3<S> dd = d(A);
    staticFor<0, M>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      staticFor<0, 3>([&](auto m_) {
        constexpr int m = decltype(m_)::value;
        out(i, P + m) = Mx(P + m, i) + C(i, P + m);
        out(i, V + m) = (dd(m) * Mx(P + m, i) + Mx(V + m, i)) + C(i, V + m);
      });
      staticFor<0, 4>([&](auto j_) {
        constexpr int j = decltype(j_)::value;
        out(i, Q + j) = Mx.col(i).dot(A.col(Q + j)) + C(i, Q + j);
      });
    });
  }
  static void Atv(const Mat<S, NX, NX>& A, const Vec<S, NX>& v, Vec<S, NX>& out) {
    out.template segment<3>(P) = v.template segment<3>(P);
    out.template segment<4>(Q).noalias() = A.template middleCols<4>(Q).transpose() * v;
    out.template segment<3>(V) =
        d(A).cwiseProduct(v.template segment<3>(P)) + v.template segment<3>(V);
  }
};

// One backward Riccati step (see the file comment). dQ / dR are diagonal additions (soft
// penalties, barrier terms). Q and R must be exactly symmetric (RiccatiQpSolver::prepare()
// checks it; the OCP makes them so): only their lower triangles are read. P_next is read in
// full (the products P B, P b, P Aq), so it must be stored whole; P_out is written whole,
// exactly symmetric (lower triangle mirrored). If want_value is false, P_out / p_out are not
// computed (stage 0, whose state is given). Returns false if the masked H is not positive
// definite.
template <typename S, int NX, int NU, bool kQuadA = false>
PAMPC_FLATTEN bool riccatiStep(const Mat<S, NX, NX>& A, const Mat<S, NX, NU>& B, const Vec<S, NX>& b,
                 const Mat<S, NX, NX>& Q, const Vec<S, NX>& dQ, const Vec<S, NX>& q,
                 const Mat<S, NU, NX>& Sx, const Mat<S, NU, NU>& R, const Vec<S, NU>& dR,
                 const Vec<S, NU>& r, const StageFixing<S, NU>& fix, const Mat<S, NX, NX>& P_next,
                 const Vec<S, NX>& p_next, bool want_value, RiccatiStage<S, NX, NU>& st,
                 Mat<S, NX, NX>& P_out, Vec<S, NX>& p_out) {
  using WithA = StageProductsWithA<S, NX, NU, kQuadA>;
  typename WithA::PaMat PA;
  WithA::PA(P_next, A, PA);
  Mat<S, NX, NU> PB;
  multiplyColumns<S, NX, NU, 0, 0>(P_next, B, PB);
  Vec<S, NX> Pb_p;
  multiplyColumns<S, NX, 1, 0, 0>(P_next, b, Pb_p);
  Pb_p += p_next;
  // H: the lower triangle (what the Cholesky reads), mirrored.
  staticFor<0, NU>([&](auto j_) {
    constexpr int j = decltype(j_)::value;
    staticFor<j, NU>([&](auto i_) {
      constexpr int i = decltype(i_)::value;
      st.H(i, j) = B.col(i).dot(PB.col(j)) + R(i, j);
      if constexpr (i == j) {
        st.H(i, i) += dR(i);
      } else {
        st.H(j, i) = st.H(i, j);
      }
    });
  });
  WithA::template MtAPlus<NU>(PB, A, Sx, st.G);  // S + B'PA = S + (PB)'A
  st.g.noalias() = B.transpose() * Pb_p;
  st.g += r;

  // Masked system: fixed rows/cols of H -> identity, rows of G -> 0, right-hand side -> the
  // fixed value. Without fixed inputs (the common case) L starts as H and the solve reads G.
  st.L = st.H;
  RowMat<S, NU, NX> Y;                  // L^{-1} G_masked
  const RowMat<S, NU, NX>* Gm = &st.G;  // G_masked
  RowMat<S, NU, 1> y = st.g;            // g_masked, then L^{-1} g_masked
  if (fix.fixed != nullptr) {
    bool any_fixed = false;
    for (int j = 0; j < NU; ++j) {
      if (fix.fixed[j] == 0) continue;
      any_fixed = true;
      const S v = (*fix.value)(j);
      for (int i = 0; i < NU; ++i) {
        if (fix.fixed[i] == 0) y(i) += st.H(i, j) * v;
      }
    }
    if (any_fixed) {
      Y = st.G;
      Gm = &Y;
      for (int j = 0; j < NU; ++j) {
        if (fix.fixed[j] == 0) continue;
        st.L.row(j).setZero();
        st.L.col(j).setZero();
        st.L(j, j) = S(1);
        Y.row(j).setZero();
        y(j) = -(*fix.value)(j);
      }
    }
  }
  if (!choleskyLower<S, NU>(st.L)) return false;

  // Y = L^{-1} G_masked, K = -L^{-T} Y; y = L^{-1} g_masked, k = -L^{-T} y.
  solveGains<S, NU, NX>(st.L, *Gm, Y, st.K);
  RowMat<S, NU, 1> kk;
  solveGains<S, NU, 1>(st.L, y, y, kk);
  st.k = kk;

  if (want_value) {
    // Lower triangle of A'PA + Q + dQ - Y'Y, mirrored: exactly symmetric (A'(PA) and the data
    // are symmetric only up to round-off), at about half the work of the full matrix.
    WithA::valueHessian(A, P_next, PA, Q, dQ, P_out);
    subtractGramLower<S, NX, NU>(Y, P_out);
    mirrorLower<S, NX>(P_out);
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
