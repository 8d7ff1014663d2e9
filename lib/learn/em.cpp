#include "learn/em.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "learn/gaussian_batch.hpp"
#include "learn/kmeans.hpp"

namespace stentsew::learn {
namespace {

void checkInput(const Eigen::MatrixXd& X, const EmOptions& o) {
  if (X.rows() == 0 || X.cols() == 0) throw std::invalid_argument("EM: no samples");
  if (!X.allFinite()) throw std::invalid_argument("EM: samples not finite");
  if (o.max_iterations < 1)
    throw std::invalid_argument(fmt::format("EM: max_iterations {} < 1", o.max_iterations));
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance))
    throw std::invalid_argument(fmt::format("EM: tolerance {} not >= 0", o.tolerance));
  if (!(o.regularisation >= 0) || !std::isfinite(o.regularisation))
    throw std::invalid_argument(fmt::format("EM: regularisation {} not >= 0", o.regularisation));
  if (o.restarts < 1) throw std::invalid_argument(fmt::format("EM: restarts {} < 1", o.restarts));
  if (!(o.min_component_samples >= 0))
    throw std::invalid_argument("EM: min_component_samples not >= 0");
}

Eigen::VectorXd regularisationPerDimension(const Eigen::MatrixXd& X, const EmOptions& o) {
  const Eigen::Index D = X.cols();
  if (!o.relative_regularisation) return Eigen::VectorXd::Constant(D, o.regularisation);
  const Eigen::RowVectorXd mean = X.colwise().mean();
  Eigen::VectorXd var =
      (X.rowwise() - mean).colwise().squaredNorm().transpose() / static_cast<double>(X.rows());
  for (Eigen::Index d = 0; d < D; ++d)
    if (!(var[d] > 0)) var[d] = 1.0;
  return o.regularisation * var;
}

// EM on the rows of X (N x D) from `gmm`. All work arrays are allocated once, before the
// loop; every inner loop runs along the N samples.
EmResult runEm(const Eigen::MatrixXd& X, Gmm gmm, const EmOptions& o) {
  const Eigen::Index D = X.cols(), N = X.rows();
  const int K = gmm.components();
  const Eigen::VectorXd reg = regularisationPerDimension(X, o);
  const double eps = 10 * std::numeric_limits<double>::epsilon();  // as sklearn, against 0/0

  detail::GaussianBatch batch;
  Eigen::MatrixXd resp(N, K), means(D, K);
  Eigen::VectorXd log_norm(N), nk(K);
  EmResult result;
  double previous = -std::numeric_limits<double>::infinity(), change = 0;

  auto degenerate = [&](const std::string& why) {
    result.status = EmStatus::Degenerate;
    result.message = fmt::format("degenerate after {} iterations: {}", result.iterations, why);
  };
  // E step: responsibilities and the mean log-likelihood under gmm; false if degenerate.
  auto expectation = [&](double& ll) {
    if (!batch.set(gmm)) {
      degenerate(fmt::format("covariance of component {} not positive definite",
                             batch.failed()));
      return false;
    }
    batch.weightedLogDensities(X, resp);
    batch.normalise(resp, log_norm);
    ll = log_norm.mean();
    if (!std::isfinite(ll)) {
      degenerate("log-likelihood not finite");
      return false;
    }
    return true;
  };

  for (int it = 0; it < o.max_iterations; ++it) {
    double ll = 0;
    if (!expectation(ll)) break;
    result.gmm = gmm;  // the last parameters known to be valid
    result.mean_log_likelihood = ll;

    // M step.
    nk = resp.colwise().sum().transpose();
    Eigen::Index smallest = 0;
    if (nk.minCoeff(&smallest) < o.min_component_samples) {
      degenerate(fmt::format("component {} collapsed (responsibility mass {:.3g} samples)",
                             smallest, nk[smallest]));
      break;
    }
    nk.array() += eps;
    gmm.priors = nk / static_cast<double>(N);
    means.noalias() = X.transpose() * resp;
    for (int k = 0; k < K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      Eigen::VectorXd& mu = gmm.means[uk];
      mu = means.col(k) / nk[k];
      Eigen::MatrixXd& S = gmm.covariances[uk];
      detail::weightedScatter(X, resp.col(k), mu, S);
      S /= nk[k];
      S.diagonal() += reg;
    }
    result.iterations = it + 1;
    change = ll - previous;
    previous = ll;
    if (std::abs(change) < o.tolerance) {
      result.status = EmStatus::Converged;
      break;
    }
  }
  if (result.status == EmStatus::Degenerate) return result;

  // The returned parameters are those after the last M step; score them.
  double ll = 0;
  if (!expectation(ll)) return result;
  result.gmm = std::move(gmm);
  result.mean_log_likelihood = ll;
  result.message = fmt::format("{} after {} iterations (last change of the mean log-likelihood "
                               "{:.3g}, tolerance {:.3g})",
                               result.status == EmStatus::Converged ? "converged"
                                                                    : "iteration limit reached",
                               result.iterations, change, o.tolerance);
  return result;
}

}  // namespace

const char* toString(EmStatus status) {
  switch (status) {
    case EmStatus::Converged: return "converged";
    case EmStatus::MaxIterations: return "max-iterations";
    case EmStatus::Degenerate: return "degenerate";
  }
  return "unknown";
}

EmResult fitGmm(const Eigen::MatrixXd& X, const Gmm& initial, const EmOptions& options) {
  checkInput(X, options);
  initial.validate();
  if (initial.dim() != X.cols())
    throw std::invalid_argument(fmt::format("EM: initial model has {} dimensions, samples {}",
                                            initial.dim(), X.cols()));
  return runEm(X, initial, options);
}

EmResult fitGmm(const Eigen::MatrixXd& X, int K, const EmOptions& options) {
  checkInput(X, options);
  if (K < 1) throw std::invalid_argument(fmt::format("EM: K = {} < 1", K));
  EmResult best;
  best.status = EmStatus::Degenerate;
  if (X.rows() < K) {
    best.message = fmt::format("{} samples for {} components", X.rows(), K);
    return best;
  }
  KMeansOptions km;
  km.regularisation = options.regularisation;
  bool have_ok = false;
  for (int r = 0; r < options.restarts; ++r) {
    const KMeansResult clusters = kmeansPlusPlus(X, K, options.seed + static_cast<unsigned>(r), km);
    if (clusters.distinct < K) {
      best.message = fmt::format("only {} distinct samples for {} components", clusters.distinct, K);
      return best;
    }
    EmResult fit = runEm(X, gmmFromClusters(X, clusters, km), options);
    if (fit.ok() && (!have_ok || fit.mean_log_likelihood > best.mean_log_likelihood)) {
      best = std::move(fit);
      have_ok = true;
    } else if (!have_ok) {
      best = std::move(fit);
    }
  }
  return best;
}

}  // namespace stentsew::learn
