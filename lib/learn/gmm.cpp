#include "learn/gmm.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "learn/gaussian_batch.hpp"

namespace stentsew::learn {

void Gmm::validate() const {
  const int K = components(), D = dim();
  auto fail = [](const std::string& what) { throw std::invalid_argument("GMM: " + what); };
  if (K < 1) fail("no components");
  if (D < 1) fail("zero-dimensional means");
  if (means.size() != static_cast<std::size_t>(K) ||
      covariances.size() != static_cast<std::size_t>(K))
    fail(fmt::format("{} priors but {} means and {} covariances", K, means.size(),
                     covariances.size()));
  double sum = 0;
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& S = covariances[uk];
    if (!std::isfinite(priors[k]) || priors[k] <= 0)
      fail(fmt::format("component {}: prior {} is not positive", k, priors[k]));
    sum += priors[k];
    if (means[uk].size() != D)
      fail(fmt::format("component {}: mean has {} entries, expected {}", k, means[uk].size(), D));
    if (!means[uk].allFinite()) fail(fmt::format("component {}: mean not finite", k));
    if (S.rows() != D || S.cols() != D)
      fail(fmt::format("component {}: covariance is {}x{}, expected {}x{}", k, S.rows(),
                       S.cols(), D, D));
    if (!S.allFinite()) fail(fmt::format("component {}: covariance not finite", k));
    const double asym = (S - S.transpose()).cwiseAbs().maxCoeff();
    if (asym > 1e-9 * S.cwiseAbs().maxCoeff())
      fail(fmt::format("component {}: covariance not symmetric (|S - S^T| = {:g})", k, asym));
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success)
      fail(fmt::format("component {}: covariance not positive definite", k));
  }
  if (std::abs(sum - 1.0) > 1e-9) fail(fmt::format("priors sum to {:.12g}, not 1", sum));
}

namespace {

// Validates the model and the samples' dimension, then evaluates the E step: the
// responsibilities (normalised in place) and each sample's log density.
void eStep(const Gmm& gmm, const Eigen::MatrixXd& X, Eigen::MatrixXd& responsibilities,
           Eigen::VectorXd& log_density) {
  gmm.validate();
  if (X.cols() != gmm.dim())
    throw std::invalid_argument(
        fmt::format("GMM: samples have {} dimensions, the model {}", X.cols(), gmm.dim()));
  detail::GaussianBatch batch;
  batch.set(gmm);
  batch.weightedLogDensities(X, responsibilities);
  batch.normalise(responsibilities, log_density);
}

}  // namespace

Eigen::VectorXd Gmm::logDensities(const Eigen::MatrixXd& X) const {
  Eigen::MatrixXd responsibilities;
  Eigen::VectorXd log_density;
  eStep(*this, X, responsibilities, log_density);
  return log_density;
}

double Gmm::logDensity(const Eigen::VectorXd& x) const {
  return logDensities(x.transpose())[0];
}

double Gmm::meanLogLikelihood(const Eigen::MatrixXd& X) const {
  if (X.rows() == 0) throw std::invalid_argument("GMM: no samples");
  return logDensities(X).mean();
}

Eigen::MatrixXd Gmm::responsibilities(const Eigen::MatrixXd& X) const {
  Eigen::MatrixXd responsibilities;
  Eigen::VectorXd log_density;
  eStep(*this, X, responsibilities, log_density);
  return responsibilities;
}

}  // namespace stentsew::learn
