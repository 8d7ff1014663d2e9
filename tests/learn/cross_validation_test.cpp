#include "learn/cross_validation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "support/gmm_checks.hpp"
#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

// Five-fold CV over K = 2..12 on samples of well-separated 7-D mixtures picks the true K.
// Three k-means++ restarts per fit: with one, k-means (Euclidean) can merge two of the
// anisotropic components in a fold, and the held-out score then favours K + 1.
TEST(CrossValidation, PicksTheTrueComponentCount) {
  struct Case {
    int true_k;
    unsigned seed;
    int k_max;  // the default 12 once; true K + 3 otherwise (to keep the test short)
  };
  for (const Case c : {Case{2, 1, 5}, Case{3, 2, 6}, Case{4, 1, 12}, Case{5, 1, 8}, Case{5, 2, 8},
                       Case{6, 2, 9}}) {
    std::mt19937_64 rng(100 * c.true_k + c.seed);
    testing::RandomMixtureOptions o;
    o.K = c.true_k;
    const Gmm truth = testing::randomMixture(rng, o);
    const auto sample = testing::sampleMixture(truth, 1000, rng);
    CvOptions cv;
    cv.k_max = c.k_max;
    cv.em.seed = c.seed;
    cv.em.restarts = 3;
    const CvResult r = selectComponentCount(sample.X, cv);
    EXPECT_EQ(r.best_k, c.true_k) << r.message;
    const auto n = static_cast<std::size_t>(c.k_max - 1);
    ASSERT_EQ(r.ks.size(), n);
    ASSERT_EQ(r.held_out_log_likelihood.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(r.ks[i], static_cast<int>(i) + 2);
      EXPECT_TRUE(std::isfinite(r.held_out_log_likelihood[i]));
    }
    // Too few components is far worse than the truth (a merged pair of separated
    // components costs O(1) nats per sample).
    if (c.true_k > 2) {
      EXPECT_LT(r.held_out_log_likelihood[static_cast<std::size_t>(c.true_k - 3)],
                r.held_out_log_likelihood[static_cast<std::size_t>(c.true_k - 2)] - 0.1);
    }
    ASSERT_EQ(r.fit.gmm.components(), c.true_k);
    EXPECT_TRUE(testing::isValidGmm(r.fit.gmm));
    // No fitted model scores held-out data much better than the true model scores the data.
    const double truth_score = truth.meanLogLikelihood(sample.X);
    const double best =
        *std::max_element(r.held_out_log_likelihood.begin(), r.held_out_log_likelihood.end());
    EXPECT_LT(best, truth_score + 0.2) << r.message;
  }
}

TEST(CrossValidation, SameResultForAnyNumberOfThreads) {
  std::mt19937_64 rng(31);
  const auto sample = testing::sampleMixture(testing::randomMixture(rng), 400, rng);
  CvOptions cv;
  cv.k_max = 6;
  cv.threads = 1;
  const CvResult one = selectComponentCount(sample.X, cv);
  cv.threads = 3;
  const CvResult three = selectComponentCount(sample.X, cv);
  EXPECT_EQ(one.held_out_log_likelihood, three.held_out_log_likelihood);
  EXPECT_EQ(one.best_k, three.best_k);
  EXPECT_EQ(one.fit.mean_log_likelihood, three.fit.mean_log_likelihood);
}

TEST(CrossValidation, ReproducibleForASeed) {
  std::mt19937_64 rng(77);
  const Eigen::MatrixXd X = testing::demonstrationLikeData(rng);
  CvOptions cv;
  cv.k_max = 6;
  const CvResult a = selectComponentCount(X, cv), b = selectComponentCount(X, cv);
  EXPECT_EQ(a.best_k, b.best_k);
  EXPECT_EQ(a.held_out_log_likelihood, b.held_out_log_likelihood);
  for (double v : a.held_out_log_likelihood) EXPECT_TRUE(std::isfinite(v));
  EXPECT_GE(a.best_k, 2);
}

TEST(CrossValidation, TooFewSamplesForLargeKIsReportedNotNaN) {
  std::mt19937_64 rng(5);
  const auto sample = testing::sampleMixture(testing::randomMixture(rng), 10, rng);
  CvOptions cv;  // 8 training samples per fold, K up to 12
  const CvResult r = selectComponentCount(sample.X, cv);
  ASSERT_EQ(r.held_out_log_likelihood.size(), 11u);
  for (std::size_t i = 0; i < r.ks.size(); ++i) {
    EXPECT_FALSE(std::isnan(r.held_out_log_likelihood[i])) << "K " << r.ks[i];
    if (r.ks[i] > 8) {
      EXPECT_EQ(r.held_out_log_likelihood[i], -std::numeric_limits<double>::infinity());
      EXPECT_EQ(r.degenerate_folds[i], 5);
    }
  }
  EXPECT_GE(r.best_k, 2);
  EXPECT_LE(r.best_k, 8);
  EXPECT_NE(r.message.find("degenerate"), std::string::npos) << r.message;
}

TEST(CrossValidation, RejectsInvalidOptions) {
  const Eigen::MatrixXd X = Eigen::MatrixXd::Random(30, 2);
  CvOptions cv;
  cv.k_min = 0;
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);
  cv = {};
  cv.k_max = 1;
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);
  cv = {};
  cv.folds = 1;
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);
  cv.folds = 31;
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);
  cv = {};
  cv.threads = -1;
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);
  Eigen::MatrixXd nan = X;
  nan(4, 1) = std::nan("");
  EXPECT_THROW(selectComponentCount(nan), std::invalid_argument);
  EXPECT_THROW(selectComponentCount(Eigen::MatrixXd(0, 2)), std::invalid_argument);
  cv = {};
  cv.groups.assign(29, 0);
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);  // not one per row
  cv.groups.assign(30, 3);
  EXPECT_THROW(selectComponentCount(X, cv), std::invalid_argument);  // one group only
}

// Folds by group on i.i.d. groups (labels unrelated to the data) still pick the true K.
TEST(CrossValidation, FoldsByRandomGroupsPickTheTrueComponentCount) {
  for (int true_k : {3, 5}) {
    std::mt19937_64 rng(700 + true_k);
    testing::RandomMixtureOptions o;
    o.K = true_k;
    const Gmm truth = testing::randomMixture(rng, o);
    const auto sample = testing::sampleMixture(truth, 1000, rng);
    CvOptions cv;
    cv.k_max = true_k + 3;
    cv.em.restarts = 3;
    std::uniform_int_distribution<int> label(0, 9);
    for (Eigen::Index i = 0; i < sample.X.rows(); ++i) cv.groups.push_back(label(rng));
    const CvResult r = selectComponentCount(sample.X, cv);
    EXPECT_EQ(r.best_k, true_k) << r.message;
    EXPECT_NE(r.message.find("5-fold"), std::string::npos) << r.message;
  }
}

// Trials as groups: 6 "trials", each a thin tube (noise 0.01) along the same 1-D path, offset
// from each other by 0.3 per axis. Sample-wise folds hold out samples whose near-duplicates
// (neighbours along their own tube) are in training, and reward modelling each tube (a large
// K); trial-wise folds score a held-out trial, which lies in none of the training tubes, and
// prefer the broad model (a small K): the held-out score of a new trial is far lower.
TEST(CrossValidation, FoldsByTrialDoNotRewardModellingEachTrial) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  const int trials = 6, per_trial = 100;
  Eigen::MatrixXd X(trials * per_trial, 3);
  std::vector<int> trial_of_row;
  for (int tr = 0; tr < trials; ++tr) {
    const Eigen::Vector2d offset(0.3 * g(rng), 0.3 * g(rng));
    for (int j = 0; j < per_trial; ++j) {
      const double t = static_cast<double>(j) / (per_trial - 1);
      X.row(tr * per_trial + j) << t, t + offset[0] + 0.01 * g(rng), offset[1] + 0.01 * g(rng);
      trial_of_row.push_back(tr);
    }
  }
  CvOptions by_sample;
  by_sample.k_max = 8;
  CvOptions by_trial = by_sample;
  by_trial.groups = trial_of_row;
  const CvResult s = selectComponentCount(X, by_sample);
  const CvResult t = selectComponentCount(X, by_trial);
  EXPECT_GE(s.best_k, 6) << s.message;  // at least one component per tube
  EXPECT_LT(t.best_k, s.best_k) << t.message;
  const auto best = [](const CvResult& r) {
    return *std::max_element(r.held_out_log_likelihood.begin(), r.held_out_log_likelihood.end());
  };
  EXPECT_LT(best(t), best(s) - 1.0);
}

}  // namespace
}  // namespace stentsew::learn
