#pragma once
// Gaussian mixture regression (the paper's eqs. 3-6): the distribution of the output
// dimensions h given the input dimensions t under a GMM over [t, h]. The input is the
// first input_dims dimensions of the model (the time t in s for a motion primitive).
//   beta_k(t)     = pi_k N(t; mu_t,k, Sigma_tt,k) / sum_j pi_j N(t; mu_t,j, Sigma_tt,j) (6)
//   mu_hat_k(t)   = mu_h,k + Sigma_ht,k Sigma_tt,k^-1 (t - mu_t,k)                      (4)
//   Sigma_hat_k   = Sigma_hh,k - Sigma_ht,k Sigma_tt,k^-1 Sigma_th,k                    (5)
//   mu_hat(t)     = sum_k beta_k mu_hat_k(t)                                           (3)
//   Sigma_hat(t)  = sum_k beta_k^2 Sigma_hat_k          (3, the paper's, GmrCovariance::Paper)
// or, with GmrCovariance::TotalCovariance, the covariance of the conditional mixture:
//   Sigma_hat(t)  = sum_k beta_k (Sigma_hat_k + mu_hat_k mu_hat_k^T) - mu_hat mu_hat^T.
// The paper's form is smaller (it treats the components as independent estimates) and
// ignores the spread between the component means; both are symmetric PSD.
#include <Eigen/Core>
#include <vector>

#include "learn/gmm.hpp"

namespace stentsew::learn {

enum class GmrCovariance { Paper, TotalCovariance };

struct GmrOptions {
  GmrCovariance covariance = GmrCovariance::Paper;
};

struct GmrPoint {
  Eigen::VectorXd mean;        // mu_hat, D - input_dims
  Eigen::MatrixXd covariance;  // Sigma_hat
  Eigen::VectorXd weights;     // beta_k, K entries summing to 1
};

class Gmr {
 public:
  // The model must pass Gmm::validate and 1 <= input_dims < dim() (std::invalid_argument).
  explicit Gmr(const Gmm& gmm, int input_dims = 1, const GmrOptions& options = {});
  // input has input_dims entries. beta is computed in the log domain, so an input far from
  // every component still gives weights summing to 1 (the nearest component in the
  // Mahalanobis sense dominates) instead of 0/0.
  GmrPoint operator()(const Eigen::VectorXd& input) const;
  GmrPoint at(double t) const;  // input_dims == 1 only (std::logic_error otherwise)

  int inputDims() const { return input_dims_; }
  int outputDims() const { return output_dims_; }
  int components() const { return static_cast<int>(components_.size()); }

 private:
  struct Component {
    double log_prior_norm;         // log pi_k - log normaliser of N(t; mu_t, Sigma_tt)
    Eigen::VectorXd mu_t, mu_h;
    Eigen::MatrixXd L_tt;          // Cholesky factor of Sigma_tt
    Eigen::MatrixXd gain;          // Sigma_ht Sigma_tt^-1
    Eigen::MatrixXd conditional;   // Sigma_hat_k (eq. 5)
  };
  int input_dims_, output_dims_;
  GmrOptions options_;
  std::vector<Component> components_;
};

}  // namespace stentsew::learn
