// Micro-benchmarks of the kinematics hot path for the Panda.

#include "control/ik/differential_ik.hpp"
#include "control/models/panda.hpp"

#include <benchmark/benchmark.h>

namespace pkc {
namespace {

constexpr auto panda = models::panda();
using Vec7 = Eigen::Matrix<double, 7, 1>;

void BM_PandaFkJacobianAndPartials(benchmark::State& state)
{
  Vec7 q(panda.q_comfort.data());
  FrameKinematics<7> frames;
  Eigen::Matrix<double, 6, 7> J;
  JacobianDerivatives<7, 6> dJ;
  for (auto _ : state) {
    forward_kinematics(panda, q, frames);
    flange_jacobian(panda, frames, J);
    flange_jacobian_derivatives(panda, frames, dJ);
    benchmark::DoNotOptimize(dJ);
    q(0) += 1e-9;
  }
}
BENCHMARK(BM_PandaFkJacobianAndPartials)->Repetitions(10)->ReportAggregatesOnly(true);

void BM_PandaChainEvaluationWithDerivatives(benchmark::State& state)
{
  Vec7 q(panda.q_comfort.data());
  ChainEvaluation<7, 6> e;
  for (auto _ : state) {
    evaluate_chain(panda, q, PseudoInverseSettings{}, Derivatives::first_order, e);
    benchmark::DoNotOptimize(e);
    q(0) += 1e-9;
  }
}
BENCHMARK(BM_PandaChainEvaluationWithDerivatives)->Repetitions(10)->ReportAggregatesOnly(true);

void BM_PandaVelocityIkDerivatives(benchmark::State& state)
{
  Vec7 q(panda.q_comfort.data());
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, q, PseudoInverseSettings{}, Derivatives::first_order, e);
  TaskReference<6> ref;
  ref.pose = e.pose;
  Eigen::Matrix<double, 7, 7> df_dq;
  Eigen::Matrix<double, 7, 7> df_du;
  const Vec7 u = Vec7::Constant(0.1);
  for (auto _ : state) {
    velocity_ik_derivatives(e, ref, u, IkGains{}, df_dq, df_du);
    benchmark::DoNotOptimize(df_dq);
  }
}
BENCHMARK(BM_PandaVelocityIkDerivatives)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace pkc

BENCHMARK_MAIN();
