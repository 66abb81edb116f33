// Gauss-Newton blocks of one least-squares residual r(x, u) with diagonal weight w:
//   [Q S'; S R] = J' W J,  [q; r] = J' W r,  J = [dr_dx dr_du].
// Residual Jacobians are mostly unit rows (state and input tracking) with a few dense rows
// (perception), so the product is accumulated row by row over the non-zeros of each row:
// about a tenth of the dense J' W J for the PAMPC residuals, and exact (only exact zeros skipped).
#pragma once

#include "firmware/common/types.hpp"

namespace pampc {

template <typename S, int NX, int NU>
struct GaussNewtonStage {
  static constexpr int NZ = NX + NU;
  Mat<S, NZ, NZ> H;  // lower triangle accumulated, then mirrored by finish()
  Vec<S, NZ> g;

  void reset() {
    H.setZero();
    g.setZero();
  }

  // Adds rows of a residual with Jacobians rx [NY x NX] and ru [NY x NU] (NU columns may be 0).
  template <int NY, class RX, class RU>
  void addResidual(const Vec<S, NY>& r, const RX& rx, const RU* ru, const Vec<S, NY>& w) {
    int idx[NZ];
    S val[NZ];
    for (int k = 0; k < NY; ++k) {
      const S wk = w[k];
      if (wk == S(0)) continue;
      int nnz = 0;
      for (int j = 0; j < NX; ++j) {
        const S v = rx(k, j);
        if (v != S(0)) {
          idx[nnz] = j;
          val[nnz] = v;
          ++nnz;
        }
      }
      if (ru != nullptr) {
        for (int j = 0; j < NU; ++j) {
          const S v = (*ru)(k, j);
          if (v != S(0)) {
            idx[nnz] = NX + j;
            val[nnz] = v;
            ++nnz;
          }
        }
      }
      const S wr = wk * r[k];
      for (int a = 0; a < nnz; ++a) {
        const S wa = wk * val[a];
        g[idx[a]] += val[a] * wr;
        for (int b = 0; b <= a; ++b) H(idx[a], idx[b]) += wa * val[b];  // idx ascending: lower
      }
    }
  }

  void finish() {
    for (int c = 1; c < NZ; ++c)
      for (int r = 0; r < c; ++r) H(r, c) = H(c, r);
  }
};

}  // namespace pampc
