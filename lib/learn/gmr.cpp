#include "learn/gmr.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace stentsew::learn {

Gmr::Gmr(const Gmm& gmm, int input_dims, const GmrOptions& options)
    : input_dims_(input_dims), output_dims_(gmm.dim() - input_dims), options_(options) {
  gmm.validate();
  if (input_dims < 1 || input_dims >= gmm.dim())
    throw std::invalid_argument(fmt::format("GMR: {} input dimensions for a {}-dimensional GMM",
                                            input_dims, gmm.dim()));
  const int I = input_dims_, O = output_dims_;
  for (int k = 0; k < gmm.components(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& S = gmm.covariances[uk];
    Component c;
    c.mu_t = gmm.means[uk].head(I);
    c.mu_h = gmm.means[uk].tail(O);
    Eigen::LLT<Eigen::MatrixXd> llt(S.topLeftCorner(I, I));
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument(fmt::format("GMR: component {}: Sigma_tt not positive definite", k));
    c.L_tt = llt.matrixL();
    // gain = Sigma_ht Sigma_tt^-1, i.e. the transpose of Sigma_tt^-1 Sigma_th.
    c.gain = llt.solve(S.topRightCorner(I, O)).transpose();
    c.conditional = S.bottomRightCorner(O, O) - c.gain * S.topRightCorner(I, O);
    c.conditional = 0.5 * (c.conditional + c.conditional.transpose());
    double log_det_L = 0;
    for (int d = 0; d < I; ++d) log_det_L += std::log(c.L_tt(d, d));
    c.log_prior_norm = std::log(gmm.priors[k]) - 0.5 * I * std::log(2 * M_PI) - log_det_L;
    components_.push_back(std::move(c));
  }
}

GmrPoint Gmr::operator()(const Eigen::VectorXd& input) const {
  if (input.size() != input_dims_ || !input.allFinite())
    throw std::invalid_argument(fmt::format("GMR: input of {} entries (expected {} finite)",
                                            input.size(), input_dims_));
  const int K = components();
  GmrPoint p;
  p.weights.resize(K);
  for (int k = 0; k < K; ++k) {  // eq. 6 in the log domain
    const Component& c = components_[static_cast<std::size_t>(k)];
    const Eigen::VectorXd z = c.L_tt.triangularView<Eigen::Lower>().solve(input - c.mu_t);
    p.weights[k] = c.log_prior_norm - 0.5 * z.squaredNorm();
  }
  const double m = p.weights.maxCoeff();
  p.weights = (p.weights.array() - m).exp();
  p.weights /= p.weights.sum();

  std::vector<Eigen::VectorXd> mu_hat(static_cast<std::size_t>(K));
  p.mean.setZero(output_dims_);
  for (int k = 0; k < K; ++k) {  // eqs. 4 and 3
    const Component& c = components_[static_cast<std::size_t>(k)];
    mu_hat[static_cast<std::size_t>(k)] = c.mu_h + c.gain * (input - c.mu_t);
    p.mean += p.weights[k] * mu_hat[static_cast<std::size_t>(k)];
  }
  p.covariance.setZero(output_dims_, output_dims_);
  for (int k = 0; k < K; ++k) {
    const Component& c = components_[static_cast<std::size_t>(k)];
    const double b = p.weights[k];
    if (options_.covariance == GmrCovariance::Paper) {
      p.covariance += b * b * c.conditional;  // eq. 3 as printed
    } else {
      const Eigen::VectorXd d = mu_hat[static_cast<std::size_t>(k)] - p.mean;
      p.covariance += b * (c.conditional + d * d.transpose());
    }
  }
  return p;
}

GmrPoint Gmr::at(double t) const {
  if (input_dims_ != 1)
    throw std::logic_error(fmt::format("GMR::at(t) on a model with {} input dimensions", input_dims_));
  return (*this)(Eigen::VectorXd::Constant(1, t));
}

}  // namespace stentsew::learn
