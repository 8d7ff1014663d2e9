#include "learn/kmeans.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "support/gmm_checks.hpp"
#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

// On well-separated clusters (Mahalanobis >= 12 apart) k-means++ and Lloyd find the true
// partition: every true cluster maps to exactly one k-means cluster.
TEST(KMeans, FindsSeparatedClusters) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937_64 rng(seed);
    testing::RandomMixtureOptions o;
    o.K = 4;
    o.separation = 12;
    o.sigma_min = o.sigma_max = 0.5;  // isotropic-ish scales, where Euclidean k-means is right
    const Gmm truth = testing::randomMixture(rng, o);
    const auto sample = testing::sampleMixture(truth, 800, rng);
    const KMeansResult r = kmeansPlusPlus(sample.X, 4, seed);
    EXPECT_EQ(r.distinct, 4);
    std::map<int, std::set<int>> image;
    for (std::size_t n = 0; n < r.labels.size(); ++n) image[sample.labels[n]].insert(r.labels[n]);
    std::set<int> used;
    for (const auto& [k, labels] : image) {
      EXPECT_EQ(labels.size(), 1u) << "seed " << seed << ": true cluster " << k << " split";
      used.insert(*labels.begin());
    }
    EXPECT_EQ(used.size(), 4u) << "seed " << seed << ": clusters merged";
    int total = 0;
    for (int c : r.counts) total += c;
    EXPECT_EQ(total, 800);
    const Gmm init = gmmFromClusters(sample.X, r);
    EXPECT_TRUE(testing::isValidGmm(init));
  }
}

TEST(KMeans, ReproducibleForASeedAndDifferentAcrossSeeds) {
  std::mt19937_64 rng(9);
  testing::RandomMixtureOptions o;
  o.K = 6;
  o.separation = 1.0;  // overlapping: the result depends on the seeding
  const auto sample = testing::sampleMixture(testing::randomMixture(rng, o), 600, rng);
  const KMeansResult a = kmeansPlusPlus(sample.X, 6, 17), b = kmeansPlusPlus(sample.X, 6, 17);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.centres, b.centres);
  bool any_different = false;
  for (unsigned s = 18; s < 24 && !any_different; ++s)
    any_different = kmeansPlusPlus(sample.X, 6, s).labels != a.labels;
  EXPECT_TRUE(any_different);
}

TEST(KMeans, InitialModelHasClusterMomentsPlusRegularisation) {
  std::mt19937_64 rng(2);
  const auto sample = testing::sampleMixture(testing::randomMixture(rng), 300, rng);
  KMeansOptions opt;
  opt.regularisation = 1e-2;
  const KMeansResult c = kmeansPlusPlus(sample.X, 3, 5, opt);
  const Gmm g = gmmFromClusters(sample.X, c, opt);
  const Eigen::RowVectorXd mean_all = sample.X.colwise().mean();
  const Eigen::VectorXd var_all =
      (sample.X.rowwise() - mean_all).colwise().squaredNorm().transpose() / 300.0;
  for (int k = 0; k < 3; ++k) {
    std::vector<Eigen::Index> rows;
    for (std::size_t n = 0; n < c.labels.size(); ++n)
      if (c.labels[n] == k) rows.push_back(static_cast<Eigen::Index>(n));
    Eigen::MatrixXd Xk = sample.X(rows, Eigen::all);
    const Eigen::RowVectorXd m = Xk.colwise().mean();
    Eigen::MatrixXd S = (Xk.rowwise() - m).transpose() * (Xk.rowwise() - m) / Xk.rows();
    S.diagonal() += 1e-2 * var_all;
    EXPECT_NEAR(g.priors[k], Xk.rows() / 300.0, 1e-12);
    EXPECT_LT((g.means[static_cast<std::size_t>(k)] - m.transpose()).norm(), 1e-10);
    EXPECT_LT((g.covariances[static_cast<std::size_t>(k)] - S).norm(), 1e-10 * S.norm());
  }
}

TEST(KMeans, CountsDistinctSeedsAndRejectsBadInput) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(10, 2);
  X.bottomRows(5).setOnes();
  const KMeansResult r = kmeansPlusPlus(X, 3, 1);
  EXPECT_EQ(r.distinct, 2);
  const KMeansResult all = kmeansPlusPlus(Eigen::MatrixXd::Random(5, 2), 5, 1);
  EXPECT_EQ(all.distinct, 5);  // K = N: every point is a centre
  for (int c : all.counts) EXPECT_EQ(c, 1);
  EXPECT_THROW(kmeansPlusPlus(X, 0, 1), std::invalid_argument);
  EXPECT_THROW(kmeansPlusPlus(X, 11, 1), std::invalid_argument);
  EXPECT_THROW(kmeansPlusPlus(Eigen::MatrixXd(0, 2), 1, 1), std::invalid_argument);
  X(0, 0) = std::nan("");
  EXPECT_THROW(kmeansPlusPlus(X, 2, 1), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::learn
