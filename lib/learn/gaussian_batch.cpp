#include "learn/gaussian_batch.hpp"

#include <cmath>
#include <limits>

namespace stentsew::learn::detail {

bool GaussianBatch::set(const Gmm& gmm) {
  const int K = gmm.components(), D = gmm.dim();
  inverse_factors_.resize(static_cast<std::size_t>(K));
  shifts_.resize(static_cast<std::size_t>(K));
  constants_.resize(K);
  failed_ = -1;
  const double log_2pi = std::log(2.0 * M_PI);
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    llt_.compute(gmm.covariances[uk]);
    if (llt_.info() != Eigen::Success || !(gmm.priors[k] > 0)) {
      failed_ = k;
      return false;
    }
    Eigen::MatrixXd& Linv = inverse_factors_[uk];
    Linv.setIdentity(D, D);
    llt_.matrixL().solveInPlace(Linv);
    double log_det_L = 0;
    for (int d = 0; d < D; ++d) log_det_L += std::log(llt_.matrixLLT()(d, d));
    shifts_[uk].noalias() = Linv * gmm.means[uk];
    constants_[k] = std::log(gmm.priors[k]) - 0.5 * D * log_2pi - log_det_L;
    if (!std::isfinite(constants_[k]) || !shifts_[uk].allFinite() || !Linv.allFinite()) {
      failed_ = k;
      return false;
    }
  }
  return true;
}

void GaussianBatch::weightedLogDensities(const Eigen::MatrixXd& Xt, Eigen::MatrixXd& out) {
  const auto K = static_cast<Eigen::Index>(inverse_factors_.size());
  out.resize(K, Xt.cols());
  work_.resize(Xt.rows(), Xt.cols());
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    work_.noalias() = inverse_factors_[uk] * Xt;
    work_.colwise() -= shifts_[uk];
    out.row(k) = (-0.5 * work_.colwise().squaredNorm()).array() + constants_[k];
  }
}

void GaussianBatch::normalise(Eigen::MatrixXd& out, Eigen::VectorXd& log_norm) {
  const Eigen::Index N = out.cols();
  log_norm.resize(N);
  for (Eigen::Index n = 0; n < N; ++n) {
    auto column = out.col(n);
    const double m = column.maxCoeff();
    if (!std::isfinite(m)) {  // only for samples at overflowing distances from every component
      log_norm[n] = -std::numeric_limits<double>::infinity();
      column.setConstant(1.0 / static_cast<double>(out.rows()));
      continue;
    }
    column.array() = (column.array() - m).exp();
    const double s = column.sum();
    column /= s;
    log_norm[n] = m + std::log(s);
  }
}

}  // namespace stentsew::learn::detail
