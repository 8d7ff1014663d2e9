#include "learn/kmeans.hpp"

#include <fmt/format.h>

#include <limits>
#include <random>
#include <stdexcept>

namespace stentsew::learn {
namespace {

// Per-dimension variance over all rows (1 for a constant column): the scale of the
// relative regularisation.
Eigen::VectorXd regularisationScale(const Eigen::MatrixXd& X) {
  const Eigen::RowVectorXd mean = X.colwise().mean();
  Eigen::VectorXd var = ((X.rowwise() - mean).colwise().squaredNorm() /
                         static_cast<double>(X.rows())).transpose();
  for (Eigen::Index d = 0; d < var.size(); ++d)
    if (!(var[d] > 0)) var[d] = 1.0;
  return var;
}

}  // namespace

KMeansResult kmeansPlusPlus(const Eigen::MatrixXd& X, int K, unsigned seed,
                            const KMeansOptions& options) {
  const Eigen::Index N = X.rows(), D = X.cols();
  if (N == 0 || D == 0) throw std::invalid_argument("k-means: no samples");
  if (!X.allFinite()) throw std::invalid_argument("k-means: samples not finite");
  if (K < 1 || K > N)
    throw std::invalid_argument(fmt::format("k-means: K = {} outside [1, N = {}]", K, N));
  if (options.lloyd_iterations < 0)
    throw std::invalid_argument("k-means: negative number of Lloyd iterations");

  std::mt19937_64 rng(seed);
  KMeansResult r;
  r.centres.resize(K, D);
  // D^2 sampling: nearest[n] = squared distance of row n to its nearest chosen centre.
  std::uniform_int_distribution<Eigen::Index> first(0, N - 1);
  r.centres.row(0) = X.row(first(rng));
  r.distinct = 1;
  Eigen::VectorXd nearest = (X.rowwise() - r.centres.row(0)).rowwise().squaredNorm();
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int k = 1; k < K; ++k) {
    const double total = nearest.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      const double u = uniform(rng) * total;
      double acc = 0;
      pick = N - 1;
      for (Eigen::Index n = 0; n < N; ++n) {
        acc += nearest[n];
        if (acc > u && nearest[n] > 0) {
          pick = n;
          break;
        }
      }
      while (nearest[pick] <= 0) --pick;  // rounding at the end of the cumulative sum
      ++r.distinct;
    }
    r.centres.row(k) = X.row(pick);
    nearest = nearest.cwiseMin((X.rowwise() - r.centres.row(k)).rowwise().squaredNorm());
  }

  // Lloyd: assign to the nearest centre, move centres to their clusters' means.
  r.labels.assign(static_cast<std::size_t>(N), -1);
  r.counts.assign(static_cast<std::size_t>(K), 0);
  Eigen::MatrixXd sums(K, D);
  for (int it = 0; it <= options.lloyd_iterations; ++it) {
    bool changed = false;
    for (Eigen::Index n = 0; n < N; ++n) {
      Eigen::Index best = 0;
      (r.centres.rowwise() - X.row(n)).rowwise().squaredNorm().minCoeff(&best);
      auto& label = r.labels[static_cast<std::size_t>(n)];
      if (label != static_cast<int>(best)) {
        label = static_cast<int>(best);
        changed = true;
      }
    }
    std::fill(r.counts.begin(), r.counts.end(), 0);
    sums.setZero();
    for (Eigen::Index n = 0; n < N; ++n) {
      const int l = r.labels[static_cast<std::size_t>(n)];
      ++r.counts[static_cast<std::size_t>(l)];
      sums.row(l) += X.row(n);
    }
    if (!changed || it == options.lloyd_iterations) break;
    for (int k = 0; k < K; ++k)
      if (r.counts[static_cast<std::size_t>(k)] > 0)
        r.centres.row(k) = sums.row(k) / r.counts[static_cast<std::size_t>(k)];
    r.iterations = it + 1;
  }
  return r;
}

Gmm gmmFromClusters(const Eigen::MatrixXd& X, const KMeansResult& c,
                    const KMeansOptions& options) {
  const Eigen::Index N = X.rows(), D = X.cols();
  const auto K = static_cast<int>(c.centres.rows());
  if (c.labels.size() != static_cast<std::size_t>(N) || c.centres.cols() != D)
    throw std::invalid_argument("k-means: clusters do not match the samples");
  const Eigen::VectorXd reg = options.regularisation * regularisationScale(X);
  const Eigen::RowVectorXd global_mean = X.colwise().mean();
  const Eigen::MatrixXd global_cov =
      (X.rowwise() - global_mean).transpose() * (X.rowwise() - global_mean) /
          static_cast<double>(N) +
      Eigen::MatrixXd(reg.asDiagonal());

  Gmm g;
  g.priors.resize(K);
  g.means.resize(static_cast<std::size_t>(K));
  g.covariances.assign(static_cast<std::size_t>(K), Eigen::MatrixXd::Zero(D, D));
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const int count = c.counts[uk];
    g.priors[k] = count > 0 ? count : 1.0;
    g.means[uk] = c.centres.row(k).transpose();
    if (count == 0) g.covariances[uk] = global_cov;
  }
  // Mean of each cluster from its points (centres are the means unless Lloyd ran 0 times).
  std::vector<Eigen::VectorXd> sums(static_cast<std::size_t>(K), Eigen::VectorXd::Zero(D));
  for (Eigen::Index n = 0; n < N; ++n)
    sums[static_cast<std::size_t>(c.labels[static_cast<std::size_t>(n)])] += X.row(n).transpose();
  for (int k = 0; k < K; ++k)
    if (c.counts[static_cast<std::size_t>(k)] > 0)
      g.means[static_cast<std::size_t>(k)] = sums[static_cast<std::size_t>(k)] /
                                             c.counts[static_cast<std::size_t>(k)];
  for (Eigen::Index n = 0; n < N; ++n) {
    const auto uk = static_cast<std::size_t>(c.labels[static_cast<std::size_t>(n)]);
    const Eigen::VectorXd d = X.row(n).transpose() - g.means[uk];
    g.covariances[uk].selfadjointView<Eigen::Lower>().rankUpdate(d);
  }
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const int count = c.counts[uk];
    if (count == 0) continue;
    Eigen::MatrixXd& S = g.covariances[uk];
    S = S.selfadjointView<Eigen::Lower>();
    S /= count;
    S.diagonal() += reg;
  }
  g.priors /= g.priors.sum();
  return g;
}

Gmm kmeansPlusPlusInit(const Eigen::MatrixXd& X, int K, unsigned seed,
                       const KMeansOptions& options) {
  return gmmFromClusters(X, kmeansPlusPlus(X, K, seed, options), options);
}

}  // namespace stentsew::learn
