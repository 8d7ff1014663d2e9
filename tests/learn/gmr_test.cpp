#include "learn/gmr.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "support/gmm_checks.hpp"
#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

using stentsew::testing::isSymmetricPositiveDefinite;

// A 7-D mixture over [t, h] whose components sit at well-separated times: mu_t,k = 10 k,
// sigma_t = 1, with random h means and random full covariances (t correlated with h).
Gmm timeSeparatedMixture(std::mt19937_64& rng, int K) {
  Gmm g;
  g.priors = Eigen::VectorXd::Constant(K, 1.0 / K);
  for (int k = 0; k < K; ++k) {
    Eigen::MatrixXd S = testing::randomCovariance(rng, 7, 0.2, 1.0);
    // Rescale so that the time variance is 1 while keeping S positive definite.
    const double st = std::sqrt(S(0, 0));
    S.row(0) /= st;
    S.col(0) /= st;
    Eigen::VectorXd m = Eigen::VectorXd::Random(7);
    m[0] = 10.0 * k;
    g.means.push_back(m);
    g.covariances.push_back(S);
  }
  return g;
}

// The conditional of a single Gaussian through its precision matrix Lambda = Sigma^-1
// (independently of the Schur-complement form GMR uses): h | t ~ N(mu_h - Lambda_hh^-1
// Lambda_ht (t - mu_t), Lambda_hh^-1).
void conditionalByPrecision(const Eigen::VectorXd& mu, const Eigen::MatrixXd& S, int I,
                            const Eigen::VectorXd& t, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  const int O = static_cast<int>(mu.size()) - I;
  const Eigen::MatrixXd L = S.inverse();
  cov = L.bottomRightCorner(O, O).inverse();
  mean = mu.tail(O) - cov * L.bottomLeftCorner(O, I) * (t - mu.head(I));
}

TEST(Gmr, SingleComponentIsTheGaussianConditional) {
  std::mt19937_64 rng(1);
  for (int I : {1, 2, 3}) {
    Gmm g;
    g.priors = Eigen::VectorXd::Constant(1, 1.0);
    g.means = {Eigen::VectorXd::Random(7)};
    g.covariances = {testing::randomCovariance(rng, 7, 0.1, 2.0)};
    for (GmrCovariance mode : {GmrCovariance::Paper, GmrCovariance::TotalCovariance}) {
      GmrOptions o;
      o.covariance = mode;
      const Gmr gmr(g, I, o);
      EXPECT_EQ(gmr.outputDims(), 7 - I);
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd t = 3 * Eigen::VectorXd::Random(I);
        Eigen::VectorXd mean;
        Eigen::MatrixXd cov;
        conditionalByPrecision(g.means[0], g.covariances[0], I, t, mean, cov);
        const GmrPoint p = gmr(t);
        EXPECT_LT((p.mean - mean).norm(), 1e-10 * (1 + mean.norm()));
        EXPECT_LT((p.covariance - cov).norm(), 1e-10 * cov.norm());
        EXPECT_DOUBLE_EQ(p.weights[0], 1.0);
      }
    }
  }
}

// At a component's time mean, with the other components 10 sigma away in time, that
// component dominates (beta ~ 1 - e^-50) and GMR returns its conditional mean, which at
// t = mu_t is mu_h itself; the paper's covariance is then Sigma_hat_k.
TEST(Gmr, DominantComponentAtItsTimeMeanGivesItsConditionalMean) {
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const Gmm g = timeSeparatedMixture(rng, 4);
    ASSERT_TRUE(testing::isValidGmm(g));
    const Gmr gmr(g);
    for (int k = 0; k < 4; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const GmrPoint p = gmr.at(g.means[uk][0]);
      EXPECT_GT(p.weights[k], 1 - 1e-15);
      EXPECT_LT((p.mean - g.means[uk].tail(6)).norm(), 1e-12) << "component " << k;
      Eigen::VectorXd mean;
      Eigen::MatrixXd cov;
      conditionalByPrecision(g.means[uk], g.covariances[uk], 1, g.means[uk].head(1), mean, cov);
      EXPECT_LT((p.covariance - cov).norm(), 1e-9 * cov.norm());
      // Away from the mean, still dominant: the regression line of that component.
      const double t = g.means[uk][0] + 1.5;
      conditionalByPrecision(g.means[uk], g.covariances[uk], 1, Eigen::VectorXd::Constant(1, t),
                             mean, cov);
      EXPECT_LT((gmr.at(t).mean - mean).norm(), 1e-6 * (1 + mean.norm()));
    }
  }
}

// Two components with equal prior and equal time marginals: beta = (1/2, 1/2) everywhere.
// Paper (eq. 3): Sigma = (S1 + S2) / 4. Total covariance: (S1 + S2) / 2 + (m1 - m2)(m1 - m2)^T / 4.
TEST(Gmr, PaperAndTotalCovarianceOnAnEqualMixture) {
  std::mt19937_64 rng(4);
  Gmm g;
  g.priors = Eigen::Vector2d(0.5, 0.5);
  for (int k = 0; k < 2; ++k) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 4);
    S(0, 0) = 2.0;  // t independent of h: conditional = Sigma_hh, mean = mu_h
    S.bottomRightCorner(3, 3) = testing::randomCovariance(rng, 3, 0.5, 1.5);
    Eigen::VectorXd m = Eigen::VectorXd::Random(4);
    m[0] = 1.0;
    g.means.push_back(m);
    g.covariances.push_back(S);
  }
  const Eigen::MatrixXd S1 = g.covariances[0].bottomRightCorner(3, 3),
                        S2 = g.covariances[1].bottomRightCorner(3, 3);
  const Eigen::VectorXd d = g.means[0].tail(3) - g.means[1].tail(3);
  GmrOptions total;
  total.covariance = GmrCovariance::TotalCovariance;
  for (double t : {-3.0, 1.0, 4.0}) {
    const GmrPoint paper = Gmr(g).at(t), tot = Gmr(g, 1, total).at(t);
    EXPECT_NEAR(paper.weights[0], 0.5, 1e-15);
    EXPECT_LT((paper.mean - 0.5 * (g.means[0].tail(3) + g.means[1].tail(3))).norm(), 1e-14);
    EXPECT_LT((paper.covariance - 0.25 * (S1 + S2)).norm(), 1e-14);
    EXPECT_LT((tot.covariance - (0.5 * (S1 + S2) + 0.25 * d * d.transpose())).norm(), 1e-13);
    EXPECT_EQ(tot.mean, paper.mean);
  }
}

// Monte Carlo: samples of the joint mixture with t in a narrow window around t0 have the
// GMR mean and (total-covariance) covariance, within sampling error.
TEST(Gmr, MatchesTheEmpiricalConditionalOfSamples) {
  std::mt19937_64 rng(6);
  testing::RandomMixtureOptions o;
  o.K = 3;
  o.D = 3;
  o.separation = 1.0;  // overlapping, so several components contribute at t0
  const Gmm g = testing::randomMixture(rng, o);
  GmrOptions total;
  total.covariance = GmrCovariance::TotalCovariance;
  const Gmr gmr(g, 1, total);
  const auto sample = testing::sampleMixture(g, 2000000, rng);
  for (double q : {0.3, 0.5, 0.7}) {
    // t0 at a quantile of the samples' t, window +-0.01 (bias O(window^2) << sampling error)
    std::vector<double> ts(sample.X.col(0).data(), sample.X.col(0).data() + sample.X.rows());
    std::nth_element(ts.begin(), ts.begin() + static_cast<long>(q * ts.size()), ts.end());
    const double t0 = ts[static_cast<std::size_t>(q * ts.size())];
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d sq = Eigen::Matrix2d::Zero();
    int n = 0;
    for (Eigen::Index i = 0; i < sample.X.rows(); ++i)
      if (std::abs(sample.X(i, 0) - t0) < 0.01) {
        const Eigen::Vector2d h = sample.X.row(i).tail(2).transpose();
        sum += h;
        sq += h * h.transpose();
        ++n;
      }
    ASSERT_GT(n, 2000);
    const Eigen::Vector2d mean = sum / n;
    const Eigen::Matrix2d cov = sq / n - mean * mean.transpose();
    const GmrPoint p = gmr.at(t0);
    for (int i = 0; i < 2; ++i) {
      const double se = std::sqrt(p.covariance(i, i) / n);
      EXPECT_NEAR(mean[i], p.mean[i], 5 * se) << "t0 " << t0 << " dim " << i;
      EXPECT_NEAR(cov(i, i), p.covariance(i, i), 5 * std::sqrt(2.0 / n) * p.covariance(i, i) + 1e-3)
          << "t0 " << t0;
    }
  }
}

TEST(Gmr, FarInputsGiveValidWeightsAndCovariancesArePositiveDefinite) {
  std::mt19937_64 rng(9);
  const Gmm g = timeSeparatedMixture(rng, 3);
  for (GmrCovariance mode : {GmrCovariance::Paper, GmrCovariance::TotalCovariance}) {
    GmrOptions o;
    o.covariance = mode;
    const Gmr gmr(g, 1, o);
    for (double t = -40; t <= 60; t += 0.5) {
      const GmrPoint p = gmr.at(t);
      ASSERT_TRUE(p.mean.allFinite()) << t;
      EXPECT_NEAR(p.weights.sum(), 1.0, 1e-12);
      EXPECT_GE(p.weights.minCoeff(), 0.0);
      EXPECT_TRUE(isSymmetricPositiveDefinite(p.covariance, 1e-12)) << "t " << t;
    }
    // Far beyond every component the weights follow the log-domain argmax of
    // pi_k N(t; mu_t,k, sigma_t,k) instead of 0 / 0.
    for (double t : {-1e4, 1e4, 1e7}) {
      const GmrPoint p = gmr.at(t);
      int expected = 0;
      double best = -1e300;
      for (int k = 0; k < 3; ++k) {
        const auto uk = static_cast<std::size_t>(k);
        const double s2 = g.covariances[uk](0, 0), d = t - g.means[uk][0];
        const double v = std::log(g.priors[k]) - 0.5 * std::log(s2) - 0.5 * d * d / s2;
        if (v > best) {
          best = v;
          expected = k;
        }
      }
      EXPECT_DOUBLE_EQ(p.weights[expected], 1.0) << t;
      EXPECT_TRUE(p.mean.allFinite());
    }
  }
}

TEST(Gmr, RejectsBadModelsAndInputs) {
  std::mt19937_64 rng(2);
  const Gmm g = timeSeparatedMixture(rng, 2);
  EXPECT_THROW(Gmr(g, 0), std::invalid_argument);
  EXPECT_THROW(Gmr(g, 7), std::invalid_argument);
  Gmm bad = g;
  bad.priors[0] = 0.9;
  EXPECT_THROW(Gmr{bad}, std::invalid_argument);
  const Gmr gmr(g);
  EXPECT_THROW(gmr(Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(gmr.at(std::nan("")), std::invalid_argument);
  EXPECT_THROW(Gmr(g, 2).at(0.0), std::logic_error);
}

}  // namespace
}  // namespace stentsew::learn
