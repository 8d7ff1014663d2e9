#pragma once
// k-means++ seeding (Arthur & Vassilvitskii 2007) followed by Lloyd iterations, used to
// initialise EM. Data matrices are N x D, one sample per row.
#include <Eigen/Core>
#include <vector>

#include "learn/gmm.hpp"

namespace stentsew::learn {

struct KMeansOptions {
  int lloyd_iterations = 10;  // at most; stops earlier when no assignment changes
  // Added to the diagonal of each initial cluster covariance, relative to the variance of
  // that dimension over all of X (as EmOptions::regularisation), so a cluster with fewer
  // than D + 1 distinct points still gives a positive definite covariance.
  double regularisation = 1e-6;
};

struct KMeansResult {
  Eigen::MatrixXd centres;         // K x D
  std::vector<int> labels;         // N, cluster index of each row of X
  std::vector<int> counts;         // K, points per cluster
  int iterations = 0;              // Lloyd iterations run
  // Distinct centres that seeding found: < K when X has fewer than K distinct rows (the
  // remaining centres then repeat a row and their clusters are empty).
  int distinct = 0;
};

// Seeds K centres by D^2 sampling (first uniformly; each next one with probability
// proportional to the squared distance to the nearest chosen centre), then runs Lloyd.
// A cluster that loses all its points keeps its centre. Deterministic for a given seed.
// Preconditions (std::invalid_argument): X non-empty and finite, 1 <= K <= N.
KMeansResult kmeansPlusPlus(const Eigen::MatrixXd& X, int K, unsigned seed,
                            const KMeansOptions& options = {});

// The initial GMM from kmeansPlusPlus (kmeansPlusPlusInit) or from given clusters
// (gmmFromClusters): priors = cluster fractions, means = centres,
// covariances = the clusters' (biased) sample covariances plus the regularisation. An
// empty cluster gets a small prior (1/N, then all renormalised) and the covariance of X.
Gmm kmeansPlusPlusInit(const Eigen::MatrixXd& X, int K, unsigned seed,
                       const KMeansOptions& options = {});
Gmm gmmFromClusters(const Eigen::MatrixXd& X, const KMeansResult& clusters,
                    const KMeansOptions& options = {});

}  // namespace stentsew::learn
