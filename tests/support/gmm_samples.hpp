#pragma once
// Seeded random Gaussian mixtures and samples of them, for the learn tests and benchmarks
// (no test framework here, so the benchmarks can include it too).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "learn/gmm.hpp"

namespace stentsew::testing {

// Random symmetric positive definite D x D matrix: a random rotation (QR of a Gaussian
// matrix) times standard deviations uniform in [sigma_min, sigma_max] on the diagonal.
inline Eigen::MatrixXd randomCovariance(std::mt19937_64& rng, int D, double sigma_min,
                                        double sigma_max) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(sigma_min, sigma_max);
  Eigen::MatrixXd A(D, D);
  for (int i = 0; i < D * D; ++i) A.data()[i] = g(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd var(D);
  for (int d = 0; d < D; ++d) var[d] = std::pow(u(rng), 2);
  Eigen::MatrixXd S = Q * var.asDiagonal() * Q.transpose();
  return 0.5 * (S + S.transpose());
}

struct RandomMixtureOptions {
  int K = 3, D = 7;
  double sigma_min = 0.3, sigma_max = 1.5;  // component standard deviations
  // Every pair of means at least this Mahalanobis distance apart under each of the two
  // covariances (8: the components overlap by well under 1e-6 of their mass).
  double separation = 8.0;
  double min_prior = 0.15;  // priors uniform then mixed towards equal so each >= this
};

inline learn::Gmm randomMixture(std::mt19937_64& rng, const RandomMixtureOptions& o = {}) {
  learn::Gmm g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  g.priors.resize(o.K);
  for (int k = 0; k < o.K; ++k) g.priors[k] = u(rng) + 0.2;
  g.priors /= g.priors.sum();
  // Mix with uniform weights so that each prior is >= min_prior.
  const double w = std::clamp((1.0 / o.K - o.min_prior) / (1.0 / o.K), 0.0, 1.0);
  g.priors = w * g.priors + Eigen::VectorXd::Constant(o.K, (1 - w) / o.K);
  g.priors /= g.priors.sum();
  for (int k = 0; k < o.K; ++k) g.covariances.push_back(randomCovariance(rng, o.D, o.sigma_min, o.sigma_max));
  // Means by rejection in a box that grows until the separation is met.
  double half = o.separation * o.sigma_max;
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < o.K; ++k) {
    for (int attempt = 0;; ++attempt) {
      if (attempt > 0 && attempt % 200 == 0) half *= 1.5;
      Eigen::VectorXd m(o.D);
      for (int d = 0; d < o.D; ++d) m[d] = (2 * u(rng) - 1) * half;
      bool ok = true;
      for (int j = 0; j < k && ok; ++j) {
        const Eigen::VectorXd diff = m - g.means[static_cast<std::size_t>(j)];
        for (int c : {j, k}) {
          const double d2 = diff.dot(g.covariances[static_cast<std::size_t>(c)].llt().solve(diff));
          if (std::sqrt(d2) < o.separation) ok = false;
        }
      }
      if (ok) {
        g.means.push_back(m);
        break;
      }
    }
  }
  return g;
}

struct MixtureSample {
  Eigen::MatrixXd X;        // N x D
  std::vector<int> labels;  // component of each row
};

inline MixtureSample sampleMixture(const learn::Gmm& g, int N, std::mt19937_64& rng) {
  const int K = g.components(), D = g.dim();
  std::vector<Eigen::MatrixXd> L;
  for (const auto& S : g.covariances) L.push_back(S.llt().matrixL());
  std::discrete_distribution<int> pick(g.priors.data(), g.priors.data() + K);
  std::normal_distribution<double> n01(0.0, 1.0);
  MixtureSample s;
  s.X.resize(N, D);
  s.labels.resize(static_cast<std::size_t>(N));
  Eigen::VectorXd z(D);
  for (int n = 0; n < N; ++n) {
    const int k = pick(rng);
    for (int d = 0; d < D; ++d) z[d] = n01(rng);
    s.X.row(n) = (g.means[static_cast<std::size_t>(k)] + L[static_cast<std::size_t>(k)] * z).transpose();
    s.labels[static_cast<std::size_t>(n)] = k;
  }
  return s;
}

// Demonstration-like 7-D data [t, x, y, z, rx, ry, rz] as the learn pipeline fits: `trials`
// time-warped repetitions of a smooth 3-D path (cm scale, m) with an orientation sweep
// (rad), `samples` per trial over `duration` s, spread that is large at the ends and small
// in the middle (the "contact"), plus measurement noise.
inline Eigen::MatrixXd demonstrationLikeData(std::mt19937_64& rng, int trials = 5,
                                             int samples = 200, double duration = 2.0) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::MatrixXd X(trials * samples, 7);
  for (int r = 0; r < trials; ++r) {
    Eigen::Matrix<double, 6, 1> offset;
    for (int i = 0; i < 6; ++i) offset[i] = n01(rng);
    const double warp = 0.15 * n01(rng);
    for (int i = 0; i < samples; ++i) {
      const double t = duration * i / (samples - 1), s = t / duration;
      const double phase = s + warp * s * (1 - s);
      const double spread = 0.2 + 4.0 * std::pow(2 * s - 1, 2);  // small mid-way
      Eigen::Matrix<double, 7, 1> x;
      x[0] = t;
      x[1] = 0.03 * std::cos(M_PI * phase) + 0.002 * spread * offset[0];
      x[2] = 0.02 * std::sin(2 * M_PI * phase) + 0.002 * spread * offset[1];
      x[3] = 0.01 * phase * phase + 0.002 * spread * offset[2];
      x[4] = 0.6 * std::sin(M_PI * phase) + 0.02 * spread * offset[3];
      x[5] = 0.3 * phase + 0.02 * spread * offset[4];
      x[6] = -0.2 * std::cos(M_PI * phase) + 0.02 * spread * offset[5];
      for (int d = 1; d < 4; ++d) x[d] += 1e-4 * n01(rng);
      for (int d = 4; d < 7; ++d) x[d] += 2e-3 * n01(rng);
      X.row(r * samples + i) = x.transpose();
    }
  }
  return X;
}

}  // namespace stentsew::testing
