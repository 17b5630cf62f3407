// pkc-bench-quasi-newton: the per-iteration cost of handing the BFGS model to the dual
// active-set QP at the Panda MPC size of B3 (98 variables): refactorising B (Cholesky and
// triangular inverse, O(n^3), what the SQP did every iteration) against carrying the BFGS update
// over to the inverse factor (O(n^2), what it does now). Google Benchmark prints the machine.

#include "optim/linalg/cholesky.hpp"
#include "optim/quasi_newton/damped_bfgs.hpp"
#include "optim/quasi_newton/inverse_factor_update.hpp"
#include "optim/splitmix64.hpp"

#include <benchmark/benchmark.h>

#include <memory>

namespace {

using namespace pkc::optim;

constexpr int n = 98;

struct Data {
  Matrix<n, n> B;
  Matrix<n, n> Z;
  Matrix<n, n> L;
  Vector<n> s;
  Vector<n> y;
  Vector<n> Bs;
  InverseFactorWorkspace<n> ws;
};

std::unique_ptr<Data> make_data()
{
  auto d = std::make_unique<Data>();
  pkc::SplitMix64 rng(98);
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
  return d;
}

void BM_RefactoriseInverseFactor(benchmark::State& state)
{
  auto d = make_data();
  for (auto _ : state) {
    d->L = d->B;
    benchmark::DoNotOptimize(pkc::linalg::cholesky_factor(d->L));
    pkc::linalg::cholesky_inverse_transpose(d->L, d->Z);
    benchmark::ClobberMemory();
  }
}

void BM_UpdateInverseFactor(benchmark::State& state)
{
  auto d = make_data();
  for (auto _ : state) {
    // The update with y = B s leaves B (nearly) unchanged, so every repetition sees the same data.
    Vector<n> r = d->y;
    benchmark::DoNotOptimize(damped_bfgs_update(d->B, d->s, r, d->Bs, true));
    benchmark::DoNotOptimize(inverse_factor_update(d->Z, d->s, r, d->Bs, d->ws));
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_RefactoriseInverseFactor)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_UpdateInverseFactor)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
