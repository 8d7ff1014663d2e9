#include "learn/gmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "support/gmm_checks.hpp"
#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

using stentsew::testing::randomCovariance;
using stentsew::testing::randomMixture;

// The test's own density: explicit inverse and determinant, no Cholesky, no log domain.
double directDensity(const Gmm& g, const Eigen::VectorXd& x) {
  double p = 0;
  for (int k = 0; k < g.components(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& S = g.covariances[uk];
    const Eigen::VectorXd d = x - g.means[uk];
    const double q = d.dot(S.inverse() * d);
    p += g.priors[k] * std::exp(-0.5 * q) /
         std::sqrt(std::pow(2 * M_PI, static_cast<double>(x.size())) * S.determinant());
  }
  return p;
}

TEST(Gmm, LogDensityMatchesTheExplicitFormula) {
  std::mt19937_64 rng(11);
  for (int K : {1, 2, 4}) {
    for (int D : {1, 3, 7, 8, 9}) {  // 1-8: the fixed-dimension kernels; 9: the general path
      testing::RandomMixtureOptions o;
      o.K = K;
      o.D = D;
      o.separation = 2.0;  // overlapping: every component contributes
      const Gmm g = randomMixture(rng, o);
      ASSERT_TRUE(testing::isValidGmm(g));
      const auto sample = testing::sampleMixture(g, 50, rng);
      const Eigen::VectorXd logs = g.logDensities(sample.X);
      double sum = 0;
      for (int n = 0; n < 50; ++n) {
        const Eigen::VectorXd x = sample.X.row(n).transpose();
        const double expected = std::log(directDensity(g, x));
        EXPECT_NEAR(g.logDensity(x), expected, 1e-9 * std::max(1.0, std::abs(expected)))
            << "K " << K << " D " << D << " sample " << n;
        EXPECT_DOUBLE_EQ(logs[n], g.logDensity(x));
        sum += expected;
      }
      EXPECT_NEAR(g.meanLogLikelihood(sample.X), sum / 50, 1e-9 * std::abs(sum / 50));
    }
  }
}

TEST(Gmm, FarAwayPointsHaveFiniteLogDensity) {
  // Two unit components at 0 and 10 (1-D and 7-D). At x = 1e4 the density underflows to 0
  // (exp(-5e7)), but log p is the dominant (nearer) component's log term, plus log(1 + e^-d)
  // with d the gap to the other term, which is ~2e5 here: exactly the nearer one's term.
  for (int D : {1, 7}) {
    Gmm g;
    g.priors = Eigen::Vector2d(0.3, 0.7);
    g.means = {Eigen::VectorXd::Zero(D), Eigen::VectorXd::Constant(D, 10.0)};
    g.covariances = {Eigen::MatrixXd::Identity(D, D), Eigen::MatrixXd::Identity(D, D)};
    for (double far : {1e3, 1e4, 1e6, -1e6}) {
      const Eigen::VectorXd x = Eigen::VectorXd::Constant(D, far);
      EXPECT_EQ(directDensity(g, x), 0.0) << "the test's premise: the density underflows";
      const int nearer = far > 0 ? 1 : 0;
      const double expected = std::log(g.priors[nearer]) - 0.5 * D * std::log(2 * M_PI) -
                              0.5 * (x - g.means[static_cast<std::size_t>(nearer)]).squaredNorm();
      const double got = g.logDensity(x);
      ASSERT_TRUE(std::isfinite(got)) << far;
      EXPECT_NEAR(got, expected, 1e-12 * std::abs(expected)) << "D " << D << " x " << far;
      const Eigen::MatrixXd R = g.responsibilities(x.transpose());
      EXPECT_DOUBLE_EQ(R(0, nearer), 1.0);
      EXPECT_LT(R(0, 1 - nearer), 1e-120);  // exp(-1e4), floored at exp(-300) (no subnormals)
    }
  }
}

TEST(Gmm, ResponsibilitiesArePosteriors) {
  std::mt19937_64 rng(5);
  testing::RandomMixtureOptions o;
  o.K = 3;
  o.separation = 1.5;
  const Gmm g = randomMixture(rng, o);
  const auto sample = testing::sampleMixture(g, 40, rng);
  const Eigen::MatrixXd R = g.responsibilities(sample.X);
  ASSERT_EQ(R.rows(), 40);
  ASSERT_EQ(R.cols(), 3);
  for (int n = 0; n < 40; ++n) {
    const Eigen::VectorXd x = sample.X.row(n).transpose();
    const double p = directDensity(g, x);
    for (int k = 0; k < 3; ++k) {
      Gmm only = g;  // pi_k N_k(x) alone, by zeroing the other components' weight
      only.priors = Eigen::VectorXd::Constant(1, 1.0);
      only.means = {g.means[static_cast<std::size_t>(k)]};
      only.covariances = {g.covariances[static_cast<std::size_t>(k)]};
      EXPECT_NEAR(R(n, k), g.priors[k] * directDensity(only, x) / p, 1e-9);
    }
    EXPECT_NEAR(R.row(n).sum(), 1.0, 1e-12);
  }
}

TEST(Gmm, ValidateRejectsInconsistentModels) {
  std::mt19937_64 rng(3);
  const Gmm good = randomMixture(rng);
  EXPECT_NO_THROW(good.validate());
  auto expectInvalid = [](const Gmm& g, const char* what) {
    EXPECT_THROW(g.validate(), std::invalid_argument) << what;
    EXPECT_THROW(g.logDensity(Eigen::VectorXd::Zero(7)), std::invalid_argument) << what;
  };
  Gmm g = good;
  g.priors[0] += 0.1;
  expectInvalid(g, "priors not summing to 1");
  g = good;
  g.priors << 1.2, -0.1, -0.1;
  expectInvalid(g, "negative prior");
  g = good;
  g.covariances[1](0, 1) += 0.5;
  expectInvalid(g, "asymmetric covariance");
  g = good;
  g.covariances[2] = -g.covariances[2];
  expectInvalid(g, "negative definite covariance");
  g = good;
  g.covariances[2](3, 3) = std::nan("");
  expectInvalid(g, "NaN covariance");
  g = good;
  g.means[0] = Eigen::VectorXd::Zero(6);
  expectInvalid(g, "mean of the wrong size");
  g = good;
  g.covariances.pop_back();
  expectInvalid(g, "missing covariance");
  expectInvalid(Gmm{}, "empty model");
  EXPECT_THROW(good.logDensity(Eigen::VectorXd::Zero(6)), std::invalid_argument);
  EXPECT_THROW(good.meanLogLikelihood(Eigen::MatrixXd(0, 7)), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::learn
