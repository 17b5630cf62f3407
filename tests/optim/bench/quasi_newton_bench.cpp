// pkc-bench-quasi-newton: the per-iteration cost of handing the BFGS model to the dual
// active-set QP at the Panda MPC size of B3 (98 variables): refactorising B (Cholesky and
// triangular inverse, O(n^3), what the SQP once did every iteration) against carrying the BFGS
// update on the inverse factor alone (Powell's damping and the O(n^2) update of Z, what it does
// now); and, at the B1 size of an unconstrained global horizon (204 variables), one quasi-Newton
// step of the dense model (update of Z, direction -Z Z^T g) against the limited-memory one (one pair pushed, two-loop recursion with
// 8 pairs). Google Benchmark prints the machine.

#include "optim/linalg/cholesky.hpp"
#include "optim/quasi_newton/damped_bfgs.hpp"
#include "optim/quasi_newton/inverse_factor_update.hpp"
#include "optim/quasi_newton/limited_memory_bfgs.hpp"
#include "optim/splitmix64.hpp"

#include <benchmark/benchmark.h>

#include <memory>

namespace {

using namespace pkc::optim;

template <int n>
struct Data {
  Matrix<n, n> B;
  Matrix<n, n> Z;
  Matrix<n, n> L;
  Vector<n> s;
  Vector<n> y;
  Vector<n> Bs;
  InverseFactorWorkspace<n> ws;
  Vector<n> g;
  Vector<n> d;
};

template <int n>
std::unique_ptr<Data<n>> make_data()
{
  auto d = std::make_unique<Data<n>>();
  pkc::SplitMix64 rng(n);
  Matrix<n, n> M;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      M(i, j) = rng.uniform(-1.0, 1.0);
    }
  }
  d->B = M * M.transpose() / n + Matrix<n, n>::Identity();
  d->L = d->B;
  (void)pkc::linalg::cholesky_factor(d->L);
  pkc::linalg::cholesky_inverse_transpose(d->L, d->Z);
  for (int i = 0; i < n; ++i) {
    d->s(i) = rng.uniform(-1.0, 1.0);
  }
  d->y = d->B * d->s;
  d->Bs = d->y;
  for (int i = 0; i < n; ++i) {
    d->g(i) = rng.uniform(-1.0, 1.0);
  }
  return d;
}

constexpr int mpc_size = 98;
constexpr int global_size = 204;

void BM_RefactoriseInverseFactor(benchmark::State& state)
{
  auto d = make_data<mpc_size>();
  for (auto _ : state) {
    d->L = d->B;
    benchmark::DoNotOptimize(pkc::linalg::cholesky_factor(d->L));
    pkc::linalg::cholesky_inverse_transpose(d->L, d->Z);
    benchmark::ClobberMemory();
  }
}

void BM_UpdateInverseFactor(benchmark::State& state)
{
  auto d = make_data<mpc_size>();
  for (auto _ : state) {
    // The update with y = B s leaves B = (Z Z^T)^{-1} (nearly) unchanged, so every repetition
    // sees the same data.
    Vector<mpc_size> r = d->y;
    benchmark::DoNotOptimize(powell_damping(d->s, r, d->Bs, true));
    benchmark::DoNotOptimize(inverse_factor_update(d->Z, d->s, r, d->Bs, 1e-8, d->ws));
    benchmark::ClobberMemory();
  }
}

void BM_DenseQuasiNewtonStep(benchmark::State& state)
{
  auto d = make_data<global_size>();
  for (auto _ : state) {
    Vector<global_size> r = d->y;
    benchmark::DoNotOptimize(powell_damping(d->s, r, d->Bs, false));
    benchmark::DoNotOptimize(inverse_factor_update(d->Z, d->s, r, d->Bs, 1e-8, d->ws));
    d->ws.w.noalias() = d->Z.transpose() * d->g;
    d->d.noalias() = -d->Z * d->ws.w;
    benchmark::ClobberMemory();
  }
}

void BM_LimitedMemoryStep(benchmark::State& state)
{
  auto d = make_data<global_size>();
  auto model = std::make_unique<LimitedMemoryBfgs<global_size, 8>>();
  for (auto _ : state) {
    benchmark::DoNotOptimize(model->push(d->s, d->y));
    model->apply_inverse(d->g, d->d);
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_RefactoriseInverseFactor)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_UpdateInverseFactor)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_DenseQuasiNewtonStep)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_LimitedMemoryStep)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
