#pragma once
// Gaussian mixture model over samples x in R^D (the paper's eqs. 1-2):
//   p(x) = sum_k pi_k N(x; mu_k, Sigma_k).
// In the learning pipeline x = [t, x, y, z, rx, ry, rz] (s, m, rad: the rotation vector
// about the primitive's mean orientation) and the first dimension is the input of GMR.
// Data matrices are N x D, one sample per row.
#include <Eigen/Core>
#include <vector>

namespace stentsew::learn {

struct Gmm {
  Eigen::VectorXd priors;                    // pi_k, K entries, each > 0, sum 1
  std::vector<Eigen::VectorXd> means;        // mu_k, K vectors of D
  std::vector<Eigen::MatrixXd> covariances;  // Sigma_k, K matrices D x D, symmetric PD

  int components() const { return static_cast<int>(priors.size()); }
  int dim() const { return means.empty() ? 0 : static_cast<int>(means.front().size()); }

  // Throws std::invalid_argument naming the component and the problem when sizes disagree,
  // a value is not finite, a prior is not positive, the priors do not sum to 1 (within
  // 1e-9) or a covariance is not symmetric (relative 1e-9) positive definite (Cholesky).
  void validate() const;

  // log p(x), evaluated with log-sum-exp over the components, so finite for points far
  // from every component (the density itself would underflow to 0). x has dim() entries.
  double logDensity(const Eigen::VectorXd& x) const;
  // log p(x_n) for every row of X (N x D).
  Eigen::VectorXd logDensities(const Eigen::MatrixXd& X) const;
  // (1/N) sum_n log p(x_n): the mean log-likelihood per sample (sklearn's score()).
  double meanLogLikelihood(const Eigen::MatrixXd& X) const;
  // Posterior probability of each component for each row of X: N x K, rows sum to 1.
  Eigen::MatrixXd responsibilities(const Eigen::MatrixXd& X) const;
};

}  // namespace stentsew::learn
