#pragma once
// Internal to lib/learn: the weighted component log-densities of a GMM for a batch of
// samples, log pi_k + log N(x_n; mu_k, Sigma_k), K x N, through one Cholesky factor per
// component (Sigma = L L^T, Mahalanobis distance |L^-1 (x - mu)|^2). Samples are the
// COLUMNS of a D x N matrix here (contiguous per sample), unlike the public N x D API.
#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <vector>

#include "learn/gmm.hpp"

namespace stentsew::learn::detail {

class GaussianBatch {
 public:
  // Factorises every covariance; false (and the index of the first failing component in
  // failed()) when one is not positive definite or a value is not finite.
  bool set(const Gmm& gmm);
  int failed() const { return failed_; }

  // out (K x N) = log pi_k + log N(x_n; mu_k, Sigma_k) for the columns of Xt (D x N).
  void weightedLogDensities(const Eigen::MatrixXd& Xt, Eigen::MatrixXd& out);

  // In place: out (K x N weighted log-densities) -> responsibilities (columns sum to 1);
  // log p(x_n) into log_norm (N). Stable for any magnitude (log-sum-exp per column).
  static void normalise(Eigen::MatrixXd& out, Eigen::VectorXd& log_norm);

 private:
  std::vector<Eigen::MatrixXd> inverse_factors_;  // L_k^-1, lower triangular
  std::vector<Eigen::VectorXd> shifts_;           // L_k^-1 mu_k
  Eigen::VectorXd constants_;                     // log pi_k - D/2 log 2 pi - log det L_k
  Eigen::MatrixXd work_;                          // D x N
  Eigen::LLT<Eigen::MatrixXd> llt_;
  int failed_ = -1;
};

}  // namespace stentsew::learn::detail
