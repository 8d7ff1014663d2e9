#pragma once
// Shared property checks of Gaussian mixtures for the learn tests.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "learn/gmm.hpp"

namespace stentsew::testing {

// Symmetric within rel_tol (relative to the largest entry) and positive definite: finite,
// smallest eigenvalue > 0 and the Cholesky factorisation succeeds. semi: >= 0 allowed.
inline ::testing::AssertionResult isSymmetricPositiveDefinite(const Eigen::MatrixXd& S,
                                                              double rel_tol = 1e-12,
                                                              bool semi = false) {
  if (S.rows() != S.cols() || S.rows() == 0)
    return ::testing::AssertionFailure() << "not square: " << S.rows() << " x " << S.cols();
  if (!S.allFinite()) return ::testing::AssertionFailure() << "not finite:\n" << S;
  const double scale = S.cwiseAbs().maxCoeff();
  const double asym = (S - S.transpose()).cwiseAbs().maxCoeff();
  if (asym > rel_tol * scale)
    return ::testing::AssertionFailure() << "not symmetric: max |S - S^T| = " << asym;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (S + S.transpose()));
  const double lmin = es.eigenvalues().minCoeff();
  if (semi ? lmin < -rel_tol * scale : !(lmin > 0))
    return ::testing::AssertionFailure() << "smallest eigenvalue " << lmin;
  if (!semi && Eigen::LLT<Eigen::MatrixXd>(S).info() != Eigen::Success)
    return ::testing::AssertionFailure() << "Cholesky fails (eigenvalue " << lmin << ")";
  return ::testing::AssertionSuccess();
}

// Priors positive and summing to 1, means finite of the model's dimension, every covariance
// symmetric positive definite.
inline ::testing::AssertionResult isValidGmm(const learn::Gmm& g, double tol = 1e-9) {
  const int K = g.components(), D = g.dim();
  if (K < 1) return ::testing::AssertionFailure() << "no components";
  if (g.means.size() != static_cast<std::size_t>(K) ||
      g.covariances.size() != static_cast<std::size_t>(K))
    return ::testing::AssertionFailure() << "sizes differ";
  if (!g.priors.allFinite() || g.priors.minCoeff() <= 0)
    return ::testing::AssertionFailure() << "priors not positive: " << g.priors.transpose();
  if (std::abs(g.priors.sum() - 1.0) > tol)
    return ::testing::AssertionFailure() << "priors sum to " << g.priors.sum();
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (g.means[uk].size() != D || !g.means[uk].allFinite())
      return ::testing::AssertionFailure() << "mean " << k << " bad: " << g.means[uk].transpose();
    auto spd = isSymmetricPositiveDefinite(g.covariances[uk]);
    if (!spd) return ::testing::AssertionFailure() << "covariance " << k << ": " << spd.message();
  }
  return ::testing::AssertionSuccess();
}

}  // namespace stentsew::testing
