// EM and model selection at the learn pipeline's problem size: 7-D demonstration-like data
// (5 trials, tests/support/gmm_samples.hpp). BM_EmFit: one fit from k-means++ with the
// default options (tolerance 1e-6, at most 300 iterations); the iterations counter says how
// many it took. BM_EmIteration: fixed 50 iterations from the same initial model, per
// iteration. BM_CrossValidation: selectComponentCount over K = 2..12 with 5 folds (55 fits
// plus the refit of the best K): one primitive of `stentsew learn`.
#include <benchmark/benchmark.h>

#include <random>

#include "learn/cross_validation.hpp"
#include "learn/em.hpp"
#include "learn/kmeans.hpp"
#include "support/gmm_samples.hpp"

namespace {

using namespace stentsew;

Eigen::MatrixXd data(int N) {
  std::mt19937_64 rng(42);
  return testing::demonstrationLikeData(rng, 5, N / 5);
}

void BM_EmFit(benchmark::State& state) {
  const Eigen::MatrixXd X = data(static_cast<int>(state.range(0)));
  const int K = static_cast<int>(state.range(1));
  int iterations = 0;
  for (auto _ : state) {
    const learn::EmResult r = learn::fitGmm(X, K);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.mean_log_likelihood);
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_EmFit)
    ->ArgsProduct({{500, 1000, 1500}, {2, 6, 12}})
    ->Unit(benchmark::kMillisecond);

void BM_EmIteration(benchmark::State& state) {
  const Eigen::MatrixXd X = data(static_cast<int>(state.range(0)));
  const int K = static_cast<int>(state.range(1));
  const learn::Gmm init = learn::kmeansPlusPlusInit(X, K, 1);
  learn::EmOptions o;
  o.tolerance = 0;
  o.max_iterations = 50;
  for (auto _ : state) benchmark::DoNotOptimize(learn::fitGmm(X, init, o).mean_log_likelihood);
  state.SetItemsProcessed(state.iterations() * o.max_iterations);  // items = EM iterations
}
BENCHMARK(BM_EmIteration)
    ->ArgsProduct({{1000}, {2, 6, 12}})
    ->Unit(benchmark::kMillisecond);

void BM_CrossValidation(benchmark::State& state) {
  const Eigen::MatrixXd X = data(static_cast<int>(state.range(0)));
  int best = 0;
  for (auto _ : state) {
    const learn::CvResult r = learn::selectComponentCount(X);
    best = r.best_k;
    benchmark::DoNotOptimize(r.held_out_log_likelihood.data());
  }
  state.counters["best_k"] = best;
}
// CV runs on worker threads: CPU time is that of the whole process, Time is wall time.
BENCHMARK(BM_CrossValidation)
    ->Arg(500)
    ->Arg(1000)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
