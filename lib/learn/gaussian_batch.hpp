#pragma once
// Internal to lib/learn: the weighted component log-densities of a GMM for a batch of
// samples, log pi_k + log N(x_n; mu_k, Sigma_k), N x K, through one Cholesky factor per
// component (Sigma = L L^T, Mahalanobis distance |L^-1 (x - mu)|^2). Samples are the rows
// of an N x D (column-major) matrix. For D <= 8 the distances (and the M step's scatter
// below) come from kernels fixed at compile time for that D, which take the samples in
// register-wide groups with all of a group's coordinates in registers; for larger D every
// inner loop runs along the samples, one column at a time.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "learn/gmm.hpp"

namespace stentsew::learn::detail {

class GaussianBatch {
 public:
  // Factorises every covariance; false (and the index of the first failing component in
  // failed()) when one is not positive definite, a prior is not positive or a value is
  // not finite.
  bool set(const Gmm& gmm);
  int failed() const { return failed_; }

  // out (N x K) = log pi_k + log N(x_n; mu_k, Sigma_k) for the rows of X (N x D).
  void weightedLogDensities(const Eigen::MatrixXd& X, Eigen::MatrixXd& out);

  // In place: out (N x K weighted log-densities) -> responsibilities (rows sum to 1);
  // log p(x_n) into log_norm (N). Stable for any magnitude (log-sum-exp per row).
  void normalise(Eigen::MatrixXd& out, Eigen::VectorXd& log_norm);

 private:
  std::vector<Eigen::MatrixXd> inverse_factors_;  // L_k^-1, lower triangular
  std::vector<Eigen::VectorXd> shifts_;           // L_k^-1 mu_k
  Eigen::VectorXd constants_;                     // log pi_k - D/2 log 2 pi - log det L_k
  Eigen::ArrayXd row_, sum_;                      // N
  Eigen::LLT<Eigen::MatrixXd> llt_;
  int failed_ = -1;
};

// The M step's scatter of one component: S (D x D, symmetric) =
// sum_n w_n (x_n - mu)(x_n - mu)^T over the rows x_n of X (N x D), w (N) the
// responsibilities, as sklearn's (resp * diff).T @ diff (unnormalised).
void weightedScatter(const Eigen::MatrixXd& X, const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::VectorXd& mu,
                     Eigen::MatrixXd& S);

}  // namespace stentsew::learn::detail
