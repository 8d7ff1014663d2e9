// Driver for tests/bench/gmm_sklearn.py (the cross-check of EM against scikit-learn):
//   bench_gmm_fit DIR N K ITERATIONS REPETITIONS SEED [relative|absolute] [REG]
// writes DIR/X.csv (N x 7 demonstration-like samples: 5 trials of N/5 samples, see
// tests/support/gmm_samples.hpp) and DIR/init.csv (the k-means++ initial GMM: per component
// one line "prior, mean (7), covariance (49, row-major)"), fits EM from that model for
// exactly ITERATIONS iterations (tolerance 0) REPETITIONS times and prints one JSON line
// with the final mean log-likelihood per sample and the wall time and the process CPU time
// of every fit (s).
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "learn/em.hpp"
#include "learn/kmeans.hpp"
#include "support/gmm_samples.hpp"

int main(int argc, char** argv) {
  using namespace stentsew;
  if (argc < 7) {
    std::cerr << "usage: bench_gmm_fit DIR N K ITERATIONS REPETITIONS SEED "
                 "[relative|absolute] [REG]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const int N = std::atoi(argv[2]), K = std::atoi(argv[3]), iterations = std::atoi(argv[4]),
            reps = std::atoi(argv[5]);
  const auto seed = static_cast<unsigned>(std::atoi(argv[6]));
  const bool relative = argc < 8 || std::string(argv[7]) != "absolute";
  const double reg = argc > 8 ? std::atof(argv[8]) : 1e-6;
  if (N < 5 || K < 1 || iterations < 1 || reps < 1) {
    std::cerr << "bench_gmm_fit: N >= 5, K, ITERATIONS, REPETITIONS >= 1\n";
    return 2;
  }

  std::mt19937_64 rng(seed);
  const Eigen::MatrixXd X = testing::demonstrationLikeData(rng, 5, N / 5);
  learn::KMeansOptions km;
  km.regularisation = reg;
  const learn::Gmm init = learn::kmeansPlusPlusInit(X, K, seed, km);

  std::ofstream xs(dir + "/X.csv"), is(dir + "/init.csv");
  xs << std::setprecision(17);
  is << std::setprecision(17);
  for (Eigen::Index n = 0; n < X.rows(); ++n)
    for (Eigen::Index d = 0; d < X.cols(); ++d) xs << X(n, d) << (d + 1 < X.cols() ? "," : "\n");
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    is << init.priors[k];
    for (Eigen::Index d = 0; d < X.cols(); ++d) is << "," << init.means[uk][d];
    for (Eigen::Index i = 0; i < X.cols(); ++i)
      for (Eigen::Index j = 0; j < X.cols(); ++j) is << "," << init.covariances[uk](i, j);
    is << "\n";
  }
  if (!xs || !is) {
    std::cerr << "bench_gmm_fit: cannot write to " << dir << "\n";
    return 3;
  }

  learn::EmOptions em;
  em.tolerance = 0;
  em.max_iterations = iterations;
  em.regularisation = reg;
  em.relative_regularisation = relative;
  auto cpuSeconds = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  std::vector<double> times, cpu_times;
  learn::EmResult r;
  for (int i = 0; i < reps; ++i) {
    const double c0 = cpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    r = learn::fitGmm(X, init, em);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu_times.push_back(cpuSeconds() - c0);
  }
  std::cout << std::setprecision(17) << "{\"N\": " << X.rows() << ", \"K\": " << K
            << ", \"iterations\": " << r.iterations << ", \"status\": \""
            << learn::toString(r.status) << "\", \"regularisation\": " << reg
            << ", \"relative\": " << (relative ? "true" : "false")
            << ", \"mean_log_likelihood\": " << r.mean_log_likelihood << ", \"times\": [";
  for (std::size_t i = 0; i < times.size(); ++i) std::cout << (i ? ", " : "") << times[i];
  std::cout << "], \"cpu_times\": [";
  for (std::size_t i = 0; i < cpu_times.size(); ++i) std::cout << (i ? ", " : "") << cpu_times[i];
  std::cout << "]}\n";
  return r.ok() ? 0 : 1;
}
