#pragma once
// Maximum-likelihood fit of a full-covariance GMM by expectation-maximisation (Dempster,
// Laird & Rubin 1977), as scikit-learn's GaussianMixture(covariance_type='full') does:
// one iteration is an E step (responsibilities under the current parameters, computed
// with a Cholesky factor per component and log-sum-exp) followed by an M step (weighted
// priors, means, covariances plus the regularisation). Data matrices are N x D.
#include <Eigen/Core>
#include <string>

#include "learn/gmm.hpp"

namespace stentsew::learn {

struct EmOptions {
  int max_iterations = 300;
  // Converged when the mean log-likelihood per sample (of the parameters entering an
  // iteration) changes by less than this between iterations (sklearn's tol). 0 runs exactly
  // max_iterations iterations.
  double tolerance = 1e-6;
  // Added to every covariance diagonal in each M step (sklearn's reg_covar). With
  // relative_regularisation (the default) the amount for dimension d is regularisation *
  // var_d, var_d being the variance of column d over all of X (1 for a constant column),
  // i.e. reg_covar on standardised data: unit-free, so seconds, metres and radians can share
  // one setting, and EM commutes with a per-dimension scaling of the data. false: the
  // amount is regularisation in the data's squared units, exactly sklearn's reg_covar.
  double regularisation = 1e-6;
  bool relative_regularisation = true;
  unsigned seed = 1;  // k-means++ seed of the first restart (restart r uses seed + r)
  int restarts = 1;   // k-means++ initialisations tried; the highest likelihood wins
  // A component whose responsibility mass N_k falls below this many samples has collapsed:
  // the fit stops as Degenerate with the last parameters (which are still valid).
  double min_component_samples = 1e-3;
};

enum class EmStatus { Converged, MaxIterations, Degenerate };
const char* toString(EmStatus status);

struct EmResult {
  Gmm gmm;  // valid (Gmm::validate) unless status is Degenerate with components() == 0
  EmStatus status = EmStatus::MaxIterations;
  std::string message;  // what happened: iterations and final change, or the degeneracy
  int iterations = 0;   // E+M iterations run
  double mean_log_likelihood = 0;  // of gmm over X, per sample
  bool ok() const { return status != EmStatus::Degenerate; }
};

// EM from kmeansPlusPlusInit(X, K, seed + r) for r < restarts; the best result that is not
// Degenerate (else the last). Fewer samples than K, or fewer distinct samples than K, is
// Degenerate with an empty gmm. Throws std::invalid_argument for an empty or non-finite X,
// K < 1 or options out of range.
EmResult fitGmm(const Eigen::MatrixXd& X, int K, const EmOptions& options = {});

// EM from the given initial model (its dimension must match X's columns; it must pass
// Gmm::validate, else std::invalid_argument). options.seed and restarts are unused.
EmResult fitGmm(const Eigen::MatrixXd& X, const Gmm& initial, const EmOptions& options = {});

}  // namespace stentsew::learn
