#include "learn/em.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <utility>

#include "learn/kmeans.hpp"
#include "support/gmm_checks.hpp"
#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

using stentsew::testing::isValidGmm;
using stentsew::testing::randomMixture;
using stentsew::testing::sampleMixture;

// The permutation of fitted components that best matches the true ones (by mean distance).
std::vector<int> matchComponents(const Gmm& truth, const Gmm& fit) {
  std::vector<int> perm(static_cast<std::size_t>(fit.components()));
  std::iota(perm.begin(), perm.end(), 0);
  std::vector<int> best = perm;
  double best_cost = 1e300;
  do {
    double cost = 0;
    for (int k = 0; k < truth.components(); ++k)
      cost += (truth.means[static_cast<std::size_t>(k)] -
               fit.means[static_cast<std::size_t>(perm[static_cast<std::size_t>(k)])])
                  .squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// EM on samples of a known, well-separated 7-D mixture recovers its parameters within
// sampling error. With separated components EM's estimates are (to far below the sampling
// error) the per-component sample moments, whose standard errors are, for n_k = N pi_k
// samples: prior sqrt(pi (1 - pi) / N); mean entry sqrt(S_dd / n_k); covariance entry
// sqrt((S_ii S_jj + S_ij^2) / n_k) (Gaussian fourth moments). Each estimate must lie within
// 5 standard errors (p ~ 6e-7 per entry; ~ 300 entries per mixture).
TEST(Em, RecoversKnownMixturesWithinSamplingError) {
  const double z = 5.0;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    std::mt19937_64 rng(seed);
    testing::RandomMixtureOptions o;
    o.K = 2 + static_cast<int>(seed % 3);
    o.D = 7;
    const Gmm truth = randomMixture(rng, o);
    const int N = 4000;
    const auto sample = sampleMixture(truth, N, rng);
    EmOptions em;
    em.seed = seed;
    const EmResult r = fitGmm(sample.X, o.K, em);
    ASSERT_EQ(r.status, EmStatus::Converged) << r.message;
    ASSERT_TRUE(isValidGmm(r.gmm));
    EXPECT_NEAR(r.mean_log_likelihood, r.gmm.meanLogLikelihood(sample.X), 1e-12);
    const std::vector<int> perm = matchComponents(truth, r.gmm);
    for (int k = 0; k < o.K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto uf = static_cast<std::size_t>(perm[uk]);
      const double pi = truth.priors[k], nk = N * pi;
      const Eigen::MatrixXd& S = truth.covariances[uk];
      EXPECT_NEAR(r.gmm.priors[perm[uk]], pi, z * std::sqrt(pi * (1 - pi) / N))
          << "seed " << seed << " component " << k;
      for (int i = 0; i < o.D; ++i) {
        EXPECT_NEAR(r.gmm.means[uf][i], truth.means[uk][i], z * std::sqrt(S(i, i) / nk))
            << "seed " << seed << " component " << k << " mean " << i;
        for (int j = 0; j <= i; ++j)
          EXPECT_NEAR(r.gmm.covariances[uf](i, j), S(i, j),
                      z * std::sqrt((S(i, i) * S(j, j) + S(i, j) * S(i, j)) / nk))
              << "seed " << seed << " component " << k << " covariance " << i << "," << j;
      }
    }
  }
}

// The same fits agree with the moments of the samples grouped by their true labels (the
// complete-data maximum-likelihood estimate), far more tightly than the sampling error.
TEST(Em, MatchesTheLabelledSampleMomentsOnSeparatedMixtures) {
  // D = 10: the M step's general path (the fixed-dimension kernels cover D <= 8).
  for (auto [seed, D] : {std::pair{7u, 0}, std::pair{8u, 0}, std::pair{9u, 0}, std::pair{10u, 2}, std::pair{11u, 10}}) {
    std::mt19937_64 rng(seed);
    testing::RandomMixtureOptions o;
    if (D > 0) o.D = D;
    o.K = 3;
    o.separation = 12;
    const Gmm truth = randomMixture(rng, o);
    const int N = 3000;
    const auto sample = sampleMixture(truth, N, rng);
    EmOptions em;
    em.regularisation = 0;
    em.tolerance = 1e-10;
    const EmResult r = fitGmm(sample.X, o.K, em);
    ASSERT_TRUE(r.ok()) << r.message;
    const std::vector<int> perm = matchComponents(truth, r.gmm);
    for (int k = 0; k < o.K; ++k) {
      const auto uf = static_cast<std::size_t>(perm[static_cast<std::size_t>(k)]);
      std::vector<int> rows;
      for (int n = 0; n < N; ++n)
        if (sample.labels[static_cast<std::size_t>(n)] == k) rows.push_back(n);
      Eigen::MatrixXd Xk(static_cast<Eigen::Index>(rows.size()), o.D);
      for (std::size_t i = 0; i < rows.size(); ++i) Xk.row(static_cast<Eigen::Index>(i)) = sample.X.row(rows[i]);
      const Eigen::RowVectorXd mean = Xk.colwise().mean();
      const Eigen::MatrixXd C = (Xk.rowwise() - mean).transpose() * (Xk.rowwise() - mean) /
                                static_cast<double>(rows.size());
      EXPECT_NEAR(r.gmm.priors[perm[static_cast<std::size_t>(k)]],
                  static_cast<double>(rows.size()) / N, 1e-8);
      EXPECT_LT((r.gmm.means[uf] - mean.transpose()).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((r.gmm.covariances[uf] - C).cwiseAbs().maxCoeff(), 1e-6 * C.cwiseAbs().maxCoeff());
    }
  }
}

TEST(Em, LogLikelihoodNeverDecreasesAndIterationCountIsExact) {
  std::mt19937_64 rng(21);
  testing::RandomMixtureOptions o;
  o.K = 4;
  o.separation = 2.5;  // overlapping, so EM needs many iterations
  const Gmm truth = randomMixture(rng, o);
  const auto sample = sampleMixture(truth, 1500, rng);
  const Gmm init = kmeansPlusPlusInit(sample.X, 4, 3);
  double previous = init.meanLogLikelihood(sample.X);
  for (int n = 1; n <= 25; ++n) {
    EmOptions em;
    em.tolerance = 0;
    em.max_iterations = n;
    em.regularisation = 0;
    const EmResult r = fitGmm(sample.X, init, em);
    ASSERT_EQ(r.status, EmStatus::MaxIterations) << r.message;
    EXPECT_EQ(r.iterations, n);
    ASSERT_TRUE(isValidGmm(r.gmm));
    EXPECT_GE(r.mean_log_likelihood, previous - 1e-12) << "iteration " << n;
    previous = r.mean_log_likelihood;
  }
}

// Relative regularisation is reg_covar on standardised data, so fitting scaled data from the
// scaled initial model gives the scaled model (same priors, means D m, covariances D S D),
// whatever the units of each column.
TEST(Em, RelativeRegularisationIsUnitFree) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd X = testing::demonstrationLikeData(rng);
  Eigen::VectorXd scale(7);
  scale << 1000, 1e-3, 2.0, 1e2, 57.3, 1.0, 1e-2;
  const Eigen::MatrixXd Xs = X * scale.asDiagonal();
  Gmm init = kmeansPlusPlusInit(X, 6, 1), init_s = init;
  for (int k = 0; k < 6; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    init_s.means[uk] = scale.asDiagonal() * init.means[uk];
    init_s.covariances[uk] = scale.asDiagonal() * init.covariances[uk] * scale.asDiagonal();
  }
  EmOptions em;
  em.regularisation = 1e-3;  // large enough to matter
  em.tolerance = 0;
  em.max_iterations = 40;
  const EmResult a = fitGmm(X, init, em), b = fitGmm(Xs, init_s, em);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(b.mean_log_likelihood, a.mean_log_likelihood - scale.array().log().sum(),
              1e-9 * std::abs(a.mean_log_likelihood));
  for (int k = 0; k < 6; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    EXPECT_NEAR(a.gmm.priors[k], b.gmm.priors[k], 1e-9);
    const Eigen::VectorXd m = scale.asDiagonal().inverse() * b.gmm.means[uk];
    EXPECT_LT((m - a.gmm.means[uk]).norm(), 1e-8 * (1 + a.gmm.means[uk].norm()));
    const Eigen::MatrixXd S =
        scale.asDiagonal().inverse() * b.gmm.covariances[uk] * scale.asDiagonal().inverse();
    EXPECT_LT((S - a.gmm.covariances[uk]).norm(), 1e-7 * a.gmm.covariances[uk].norm());
  }
  // Absolute regularisation in the same units is not unit-free: it differs.
  em.relative_regularisation = false;
  const EmResult c = fitGmm(X, init, em), d = fitGmm(Xs, init_s, em);
  EXPECT_GT(std::abs(d.mean_log_likelihood - (c.mean_log_likelihood - scale.array().log().sum())),
            1e-3);
}

TEST(Em, FewerSamplesThanComponentsIsDegenerate) {
  std::mt19937_64 rng(2);
  const auto sample = sampleMixture(randomMixture(rng), 4, rng);
  const EmResult r = fitGmm(sample.X, 5);
  EXPECT_EQ(r.status, EmStatus::Degenerate);
  EXPECT_EQ(r.gmm.components(), 0);
  EXPECT_NE(r.message.find("4 samples for 5 components"), std::string::npos) << r.message;
}

TEST(Em, DuplicatePointsAreRegularisedOrDegenerate) {
  // All samples identical: one component is the point with the regularisation as covariance
  // (the column variances are 0, so the amount is absolute: 1e-6).
  const Eigen::MatrixXd same = Eigen::MatrixXd::Constant(50, 7, 0.25);
  const EmResult one = fitGmm(same, 1);
  ASSERT_TRUE(one.ok()) << one.message;
  ASSERT_TRUE(isValidGmm(one.gmm));
  EXPECT_TRUE(one.gmm.means[0].isApprox(Eigen::VectorXd::Constant(7, 0.25)));
  EXPECT_TRUE(one.gmm.covariances[0].isApprox(1e-6 * Eigen::MatrixXd::Identity(7, 7)));
  EXPECT_TRUE(std::isfinite(one.mean_log_likelihood));
  // Two distinct points repeated, three components: not enough distinct samples.
  Eigen::MatrixXd two = same;
  two.topRows(20).setConstant(-1.0);
  const EmResult three = fitGmm(two, 3);
  EXPECT_EQ(three.status, EmStatus::Degenerate);
  EXPECT_NE(three.message.find("2 distinct samples for 3 components"), std::string::npos)
      << three.message;
  // ... and two components fit them exactly, each with the regularisation as covariance.
  const EmResult fit2 = fitGmm(two, 2);
  ASSERT_TRUE(fit2.ok()) << fit2.message;
  ASSERT_TRUE(isValidGmm(fit2.gmm));
  EXPECT_TRUE(std::isfinite(fit2.mean_log_likelihood));
}

TEST(Em, CollapsedComponentIsReportedNotNaN) {
  std::mt19937_64 rng(8);
  testing::RandomMixtureOptions o;
  o.K = 2;
  const Gmm truth = randomMixture(rng, o);
  const auto sample = sampleMixture(truth, 500, rng);
  // A third component far from every sample gets no responsibility: it collapses.
  Gmm init = truth;
  init.priors = Eigen::Vector3d(0.45, 0.45, 0.1);
  init.means.push_back(Eigen::VectorXd::Constant(7, 1e4));
  init.covariances.push_back(Eigen::MatrixXd::Identity(7, 7));
  const EmResult r = fitGmm(sample.X, init);
  EXPECT_EQ(r.status, EmStatus::Degenerate);
  EXPECT_NE(r.message.find("component 2 collapsed"), std::string::npos) << r.message;
  ASSERT_TRUE(isValidGmm(r.gmm));  // the last valid parameters
  EXPECT_TRUE(std::isfinite(r.mean_log_likelihood));

  // A single outlier far away gets its own component from k-means++; its covariance is the
  // regularisation alone (a singular sample covariance otherwise): finite, valid.
  Eigen::MatrixXd X = sample.X;
  X.conservativeResize(X.rows() + 1, Eigen::NoChange);
  X.row(X.rows() - 1).setConstant(500.0);
  const EmResult out = fitGmm(X, 3);
  ASSERT_TRUE(out.ok()) << out.message;
  ASSERT_TRUE(isValidGmm(out.gmm));
  EXPECT_TRUE(std::isfinite(out.mean_log_likelihood));
  int lone = -1;
  for (int k = 0; k < 3; ++k)
    if (out.gmm.means[static_cast<std::size_t>(k)].isApprox(Eigen::VectorXd::Constant(7, 500.0)))
      lone = k;
  ASSERT_GE(lone, 0) << "the outlier has its own component";
  EXPECT_NEAR(out.gmm.priors[lone], 1.0 / X.rows(), 1e-9);
}

TEST(Em, FarAwayOutliersKeepTheLikelihoodFinite) {
  std::mt19937_64 rng(12);
  const auto sample = sampleMixture(randomMixture(rng), 600, rng);
  const EmResult r = fitGmm(sample.X, 3);
  ASSERT_TRUE(r.ok());
  Eigen::MatrixXd far = sample.X.topRows(10);
  far.array() += 1e5;
  const double ll = r.gmm.meanLogLikelihood(far);
  EXPECT_TRUE(std::isfinite(ll));
  EXPECT_LT(ll, -1e8);
}

TEST(Em, RestartsKeepTheBestAndAreReproducible) {
  std::mt19937_64 rng(30);
  testing::RandomMixtureOptions o;
  o.K = 5;
  o.separation = 3;
  const auto sample = sampleMixture(randomMixture(rng, o), 800, rng);
  EmOptions em;
  double best = -1e300;
  for (unsigned s = 1; s <= 4; ++s) {
    em.seed = s;
    best = std::max(best, fitGmm(sample.X, 5, em).mean_log_likelihood);
  }
  em.seed = 1;
  em.restarts = 4;
  const EmResult r = fitGmm(sample.X, 5, em);
  EXPECT_DOUBLE_EQ(r.mean_log_likelihood, best);
  EXPECT_DOUBLE_EQ(fitGmm(sample.X, 5, em).mean_log_likelihood, r.mean_log_likelihood);
}

TEST(Em, RejectsInvalidInput) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(20, 3);
  EXPECT_THROW(fitGmm(X, 0), std::invalid_argument);
  EXPECT_THROW(fitGmm(Eigen::MatrixXd(0, 3), 2), std::invalid_argument);
  EmOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(fitGmm(X, 2, bad), std::invalid_argument);
  bad = {};
  bad.regularisation = -1;
  EXPECT_THROW(fitGmm(X, 2, bad), std::invalid_argument);
  bad = {};
  bad.tolerance = std::nan("");
  EXPECT_THROW(fitGmm(X, 2, bad), std::invalid_argument);
  const Gmm init = kmeansPlusPlusInit(X, 2, 1);
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Random(20, 4), init), std::invalid_argument);
  X(3, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(fitGmm(X, 2), std::invalid_argument);
  Gmm broken = init;
  broken.priors[0] = 2;
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Random(20, 3), broken), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::learn
