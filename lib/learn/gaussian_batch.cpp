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

void GaussianBatch::weightedLogDensities(const Eigen::MatrixXd& X, Eigen::MatrixXd& out) {
  const auto K = static_cast<Eigen::Index>(inverse_factors_.size());
  const Eigen::Index N = X.rows(), D = X.cols();
  out.resize(N, K);
  row_.resize(N);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& Linv = inverse_factors_[uk];
    // Squared Mahalanobis distance, accumulated one row of L^-1 (x - mu) at a time.
    auto q = out.col(k).array();
    q.setZero();
    for (Eigen::Index i = 0; i < D; ++i) {
      row_ = Linv(i, 0) * X.col(0).array() - shifts_[uk][i];
      for (Eigen::Index j = 1; j <= i; ++j) row_ += Linv(i, j) * X.col(j).array();
      q += row_.square();
    }
    q = constants_[k] - 0.5 * q;
  }
}

void GaussianBatch::normalise(Eigen::MatrixXd& out, Eigen::VectorXd& log_norm) {
  const Eigen::Index N = out.rows(), K = out.cols();
  log_norm.resize(N);
  auto m = log_norm.array();
  m = out.col(0).array();
  for (Eigen::Index k = 1; k < K; ++k) m = m.max(out.col(k).array());
  sum_.setZero(N);
  // Terms below e^-300 of the largest are raised to e^-300: that changes no sum or
  // responsibility by more than K e^-300 (1e-130) relative, and keeps exp and the M step's
  // products away from subnormal numbers, each of which would cost a microcode assist.
  constexpr double floor = -300;
  for (Eigen::Index k = 0; k < K; ++k) {
    out.col(k).array() = (out.col(k).array() - m).max(floor).exp();
    sum_ += out.col(k).array();
  }
  row_ = sum_.inverse();
  for (Eigen::Index k = 0; k < K; ++k) out.col(k).array() *= row_;
  m += sum_.log();
  // A row whose largest term is not finite (only at overflowing distances from every
  // component): log p = -inf, responsibilities uniform.
  if (!m.isFinite().all())
    for (Eigen::Index n = 0; n < N; ++n)
      if (!std::isfinite(m[n])) {
        m[n] = -std::numeric_limits<double>::infinity();
        out.row(n).setConstant(1.0 / static_cast<double>(K));
      }
}

}  // namespace stentsew::learn::detail
