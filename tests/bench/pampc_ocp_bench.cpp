// Cost of the PAMPC residuals per shooting node (what one SQP linearisation calls N times).
#include <benchmark/benchmark.h>

#include "firmware/model/camera_projection.hpp"
#include "firmware/model/quaternion.hpp"
#include "firmware/ocp/pampc_ocp.hpp"

namespace {

using namespace pampc;

template <typename S>
void setUp(PampcOcp<S, 40>& ocp, bool perception) {
  PoiSet<S, 1> poi;
  poi.count = 1;
  poi.position_w[0] = Vec3<S>(S(2), S(0.3), S(-1));
  poi.velocity_w[0] = Vec3<S>(S(0.1), S(0), S(0));
  poi.weight[0] = S(1);
  for (int i = 0; i < 40; ++i) (void)ocp.setPoi(i, poi);
  (void)ocp.setPerceptionEnabled(perception);
}

template <typename S>
void BM_StageResidual(benchmark::State& state) {
  PampcOcp<S, 40> ocp;
  setUp(ocp, state.range(0) != 0);
  Vec<S, kNx> x;
  x << S(0.1), S(-0.2), S(1.0), quat::fromRotationVector(Vec3<S>(S(0.1), S(-0.05), S(0.3))),
      S(0.5), S(0.1), S(-0.1);
  const Vec<S, kNu> u(S(9.9), S(0.2), S(-0.1), S(0.05));
  Vec<S, PampcOcp<S, 40>::kNy> r, w;
  Mat<S, PampcOcp<S, 40>::kNy, kNx> jx;
  Mat<S, PampcOcp<S, 40>::kNy, kNu> ju;
  int i = 0;
  for (auto _ : state) {
    ocp.stageResidual(i, x, u, r, jx, ju);
    ocp.stageWeight(i, w);
    benchmark::DoNotOptimize(r.data());
    benchmark::DoNotOptimize(jx.data());
    benchmark::DoNotOptimize(ju.data());
    i = (i + 1) % 20;
  }
}
BENCHMARK_TEMPLATE(BM_StageResidual, double)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_StageResidual, float)->Arg(0)->Arg(1);

template <typename S>
void BM_ProjectImageWithJacobians(benchmark::State& state) {
  CameraModel<S> cam;
  (void)cam.setExtrinsics(Vec3<S>(S(0.05), S(0), S(0)),
                          Vec4<S>(S(0.2705981), S(-0.6532815), S(0.6532815), S(-0.2705981)));
  Vec<S, kNx> x;
  x << S(0.1), S(-0.2), S(1.0), quat::fromRotationVector(Vec3<S>(S(0.1), S(-0.05), S(0.3))),
      S(0.5), S(0.1), S(-0.1);
  const Vec<S, kNu> u(S(9.9), S(0.2), S(-0.1), S(0.05));
  const Vec3<S> p_f(S(2), S(0.3), S(-1)), v_f(S(0.1), S(0), S(0));
  CameraProjection<S> out;
  ImageJacobians<S> jac;
  for (auto _ : state) {
    cam.projectImageWithJacobians(x, u, p_f, v_f, out, jac);
    benchmark::DoNotOptimize(out.s.data());
    benchmark::DoNotOptimize(jac.dsdot_dx.data());
  }
}
BENCHMARK_TEMPLATE(BM_ProjectImageWithJacobians, double);
BENCHMARK_TEMPLATE(BM_ProjectImageWithJacobians, float);

}  // namespace
