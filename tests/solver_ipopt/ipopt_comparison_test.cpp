// The converged SQP (SqpRti::solveToConvergence with the product Riccati QP) against Ipopt on
// the same NLP (multiple_shooting_nlp.hpp): hover-to-hover with and without perception, and a
// circle reference. A Gauss-Newton SQP fixed point is a KKT point of the NLP (its gradient and
// constraints are exact; only the Hessian is approximate), so both must land on the same point.
#include <IpIpoptApplication.hpp>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "firmware/ocp/pampc_ocp_impl.hpp"      // capacity 30: not a library instance
#include "firmware/solver/riccati_qp_impl.hpp"  // (nor of the QP)
#include "firmware/solver/sqp_rti.hpp"
#include "tests/solver_ipopt/multiple_shooting_nlp.hpp"
#include "toolchain/timing/synthetic_scenario.hpp"

namespace pampc {
namespace {

constexpr int kNmax = 30;  // a size without extern QP instances: this suite is header-only
using Ocp = PampcOcp<double, kNmax>;
using Solver = SqpRti<Ocp>;
using Scenario = timing::SyntheticScenario<double, kNmax>;
using Nlp = test::MultipleShootingNlp<Ocp>;

struct Comparison {
  double input_error = 1e9;  // max |u_sqp - u_ipopt| / max(1, max |u_ipopt|)
  double state_error = 1e9;
  double bound_activity = 0;  // max over nodes of how close an input is to its bound (0 = at)
  bool ipopt_ok = false;
  Status sqp_status = Status::kNotInitialised;
};

// The field-of-view band (fov_band_px) is left out of every comparison: its rows are a damping
// of the real-time iteration (Hessian only, zero gradient), not part of the NLP, and Ipopt's
// line search does not accept a Hessian that is no derivative (restoration failure).
Comparison compare(timing::ReferenceKind kind, bool perception, int nodes, double q_field_of_view) {
  auto ocp = std::make_unique<Ocp>();
  {
    PampcCamera<double> cam = ocp->camera();
    cam.fov_band_px = 0.0;
    EXPECT_EQ(Status(ocp->setCamera(cam)), Status::kOk);
    PampcWeights<double> w = ocp->weights();
    w.Q_field_of_view = q_field_of_view;
    EXPECT_EQ(Status(ocp->setWeights(w)), Status::kOk);
  }
  Scenario sc;
  sc.kind = kind;
  sc.period_s = 1e9;
  EXPECT_EQ(ocp->setHorizon(nodes, 0.1), Status::kOk);
  (void)ocp->setPerceptionEnabled(perception);
  sc.setReferences(*ocp, 0.0);
  Vec<double, kNx> x0 = sc.initialState();
  if (kind == timing::ReferenceKind::kCircle) x0[sx::kPos + 1] += 0.5;  // start off the circle
  const Vec<double, kNu> u_init = sc.referenceInput();

  Comparison c;
  auto sqp = std::make_unique<Solver>();
  EXPECT_EQ(sqp->initialise(*ocp, x0, u_init), Status::kOk);
  c.sqp_status = sqp->solveToConvergence(*ocp, x0, 200, 1e-11);

  Ipopt::SmartPtr<Nlp> nlp = new Nlp(*ocp, x0, u_init);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-12);
  app->Options()->SetNumericValue("acceptable_tol", 1e-12);
  app->Options()->SetIntegerValue("max_iter", 5000);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (app->Initialize() != Ipopt::Solve_Succeeded) return c;
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  c.ipopt_ok = (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level);
  if (!c.ipopt_ok) {
    ADD_FAILURE() << "Ipopt returned " << static_cast<int>(st);
    return c;
  }

  double du = 0, su = 0, dx = 0, sx_ = 0, activity = 1e9;
  for (int i = 0; i < nodes; ++i) {
    du = std::max(du, (sqp->input(i) - nlp->u_opt[i]).cwiseAbs().maxCoeff());
    su = std::max(su, nlp->u_opt[i].cwiseAbs().maxCoeff());
    Vec<double, kNu> lb, ub;
    ocp->inputBounds(i, lb, ub);
    activity = std::min({activity, (nlp->u_opt[i] - lb).minCoeff(), (ub - nlp->u_opt[i]).minCoeff()});
  }
  for (int i = 0; i <= nodes; ++i) {
    dx = std::max(dx, (sqp->state(i) - nlp->x_opt[i]).cwiseAbs().maxCoeff());
    sx_ = std::max(sx_, nlp->x_opt[i].cwiseAbs().maxCoeff());
  }
  c.input_error = du / std::max(1.0, su);
  c.state_error = dx / std::max(1.0, sx_);
  c.bound_activity = activity;
  std::printf("SQP %d iterations, inputs rel. error %.2e, states rel. error %.2e, "
              "closest input to a bound %.2e\n",
              sqp->lastSqpIterations(), c.input_error, c.state_error, c.bound_activity);
  return c;
}

// Both solvers succeeded and landed on the same point (relative 1e-5 on inputs and states).
void expectSameOptimum(const Comparison& c) {
  ASSERT_TRUE(c.ipopt_ok);
  ASSERT_EQ(c.sqp_status, Status::kOk);
  EXPECT_LT(c.input_error, 1e-5);
  EXPECT_LT(c.state_error, 1e-5);
}

TEST(SqpRtiVsIpopt, ConvergesToIpoptOptimumOnHoverToHoverWithoutPerception) {
  const Comparison c = compare(timing::ReferenceKind::kHover, false, 20, 0.0);
  expectSameOptimum(c);
  EXPECT_LT(c.bound_activity, 1e-6);  // the 2 m jump hits an input bound: bounds are exercised
}

// The perception cost alone (smooth).
TEST(SqpRtiVsIpopt, ConvergesToIpoptOptimumOnHoverToHoverWithPerception) {
  expectSameOptimum(compare(timing::ReferenceKind::kHover, true, 20, 0.0));
}

// With the field-of-view rows on (a one-sided hinge: C1, its curvature jumps at the border), at
// 2000; at the default 20000 Ipopt's restoration phase fails on this problem (the hinge's
// curvature jumps by the weight at the border), so the default weight is checked on the circle.
TEST(SqpRtiVsIpopt, ConvergesToIpoptOptimumOnHoverToHoverWithTheFieldOfViewHinge) {
  expectSameOptimum(compare(timing::ReferenceKind::kHover, true, 20, 2000.0));
}

TEST(SqpRtiVsIpopt, ConvergesToIpoptOptimumOnCircleWithPerception) {
  expectSameOptimum(compare(timing::ReferenceKind::kCircle, true, 20, 20000.0));
}

}  // namespace
}  // namespace pampc
