// The QP solver's prepare/solve allocate nothing (global allocation counter).
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "firmware/solver/riccati_qp_instances.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/sanitizer.hpp"

namespace pampc {
namespace {

template <typename S>
void fillQp(OcpQpData<S, 10, 4, 3, 40>& qp, std::mt19937& rng) {
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  qp.horizon_nodes = 20;
  for (int i = 0; i <= 20; ++i) {
    qp.Q[i] = Mat<S, 10, 10>::Identity();
    qp.q[i].setConstant(S(ud(rng)));
    qp.xs_lb[i].setConstant(S(-0.2));
    qp.xs_ub[i].setConstant(S(0.2));
    if (i == 20) break;
    qp.A[i] = Mat<S, 10, 10>::Identity();
    for (int r = 0; r < 9; ++r) qp.A[i](r, r + 1) = S(0.1);
    qp.B[i].setZero();
    for (int r = 0; r < 4; ++r) qp.B[i](6 + r, r) = S(0.1);
    qp.b[i].setConstant(S(0.01));
    qp.S_ux[i].setZero();
    qp.R[i] = S(0.1) * Mat<S, 4, 4>::Identity();
    qp.r[i].setConstant(S(ud(rng)));
    qp.du_lb[i].setConstant(S(-0.5));
    qp.du_ub[i].setConstant(S(0.5));
  }
  for (int k = 0; k < 3; ++k) qp.soft_index[k] = 7 + k;
  qp.soft_rho.setConstant(S(10));
}

template <typename S>
void expectNoAllocations(QpMethod method, int calls) {
  auto qp = std::make_unique<OcpQpData<S, 10, 4, 3, 40>>();
  auto solver = std::make_unique<RiccatiQpSolver<S, 10, 4, 3, 40>>();
  auto sol = std::make_unique<OcpQpSolution<S, 10, 4, 40>>();
  std::mt19937 rng(1);
  fillQp(*qp, rng);
  solver->settings.method = method;
  Vec<S, 10> dx0 = Vec<S, 10>::Constant(S(1));
  int usable = 0;
  test::AllocationScope scope;
  for (int k = 0; k < calls; ++k) {
    dx0(k % 10) = S((k % 7) - 3);  // active bounds come and go
    if (solver->prepare(*qp) != Status::kOk) continue;
    usable += isUsable(solver->solve(*qp, dx0, *sol)) ? 1 : 0;
    solver->shiftWorkingSet();
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(usable, calls);
}

TEST(RiccatiQpHeap, TenThousandActiveSetPrepareAndSolveCallsAllocateNothing) {
  expectNoAllocations<double>(QpMethod::kActiveSet, test::soakIterations(5000));  // 10^4 calls
  expectNoAllocations<float>(QpMethod::kActiveSet, test::soakIterations(500));
}

TEST(RiccatiQpHeap, InteriorPointSolvesAllocateNothing) {
  expectNoAllocations<double>(QpMethod::kInteriorPoint, test::soakIterations(200));
}

}  // namespace
}  // namespace pampc
