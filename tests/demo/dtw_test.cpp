#include "demo/dtw.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geom/so3.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::demo {
namespace {

// A smooth 6-D path: position (m) and orientation along phase u in [0, 1].
geom::Pose pathAt(double u) {
  const Eigen::Vector3d p(0.02 * std::sin(3 * u), 0.01 * u * u, 0.015 * std::cos(2 * u));
  return geom::makePose(geom::expSO3(Eigen::Vector3d(0.8 * u, -0.3 * std::sin(4 * u), 0.2)), p);
}

// Samples of the path at n phases warped by w(s) = s + e sin(2 pi s) / (2 pi).
PrimitiveSamples warped(std::size_t n, double e, double duration) {
  PrimitiveSamples s;
  s.primitive = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = double(i) / double(n - 1);
    s.t.push_back(v * duration);
    s.T_ref_x.push_back(pathAt(v + e * std::sin(2 * M_PI * v) / (2 * M_PI)));
  }
  return s;
}

TEST(Dtw, RecoversAKnownTimeWarp) {
  for (double e : {-0.5, 0.3, 0.6}) {
    const PrimitiveSamples ref = warped(200, 0, 4), tr = warped(150, e, 3);
    const DtwOptions o{0.3, 0.01};
    const DtwPath p = dtw(dtwFeatures(tr, Eigen::Matrix3d::Identity(), o), dtwFeatures(ref, Eigen::Matrix3d::Identity(), o), o);
    for (const auto& [i, j] : p.path) {
      const double v = double(i) / 149;
      const double want = (v + e * std::sin(2 * M_PI * v) / (2 * M_PI)) * 199;  // the reference sample
      EXPECT_NEAR(double(j), want, 1.5) << "e = " << e << ", i = " << i;
    }
  }
}

TEST(Dtw, PathStaysInTheBandAndIsMonotone) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 1);
  for (int rep = 0; rep < 20; ++rep) {
    const std::size_t n = 20 + rng() % 60, m = 20 + rng() % 60;
    Eigen::MatrixXd a(n, 3), b(m, 3);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = g(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = g(rng);
    const double band = 0.05 + 0.05 * (rep % 4);
    const DtwPath p = dtw(a, b, {band, 0.01});
    const double w = std::max(band, 1.0 / double(std::min(n, m) - 1));
    ASSERT_EQ(p.path.front(), std::make_pair(std::size_t(0), std::size_t(0)));
    ASSERT_EQ(p.path.back(), std::make_pair(n - 1, m - 1));
    double cost = 0;
    for (std::size_t k = 0; k < p.path.size(); ++k) {
      const auto [i, j] = p.path[k];
      EXPECT_LE(std::abs(double(i) / double(n - 1) - double(j) / double(m - 1)), w + 1e-12);
      cost += (a.row(i) - b.row(j)).norm();
      if (k > 0) {
        const auto [pi, pj] = p.path[k - 1];
        EXPECT_TRUE((i == pi + 1 || i == pi) && (j == pj + 1 || j == pj) && (i + j > pi + pj));
      }
    }
    EXPECT_NEAR(cost, p.cost, 1e-9);
    // A narrower band can only cost more than the unconstrained alignment.
    EXPECT_GE(p.cost, dtw(a, b, {1.0, 0.01}).cost - 1e-9);
  }
}

// Unconstrained DTW by exhaustive recursion over all monotone paths (small sizes only).
double bruteForce(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index i, Eigen::Index j) {
  const double c = (a.row(i) - b.row(j)).norm();
  if (i == 0 && j == 0) return c;
  double best = std::numeric_limits<double>::infinity();
  if (i > 0) best = std::min(best, bruteForce(a, b, i - 1, j));
  if (j > 0) best = std::min(best, bruteForce(a, b, i, j - 1));
  if (i > 0 && j > 0) best = std::min(best, bruteForce(a, b, i - 1, j - 1));
  return c + best;
}

TEST(Dtw, UnconstrainedCostIsTheMinimumOverAllPaths) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  for (int rep = 0; rep < 10; ++rep) {
    Eigen::MatrixXd a(5 + rep % 3, 2), b(6, 2);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = g(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = g(rng);
    EXPECT_NEAR(dtw(a, b, {1.0, 0.01}).cost, bruteForce(a, b, a.rows() - 1, b.rows() - 1), 1e-12);
  }
}

TEST(AlignTrials, IdenticalTrialsAreLeftAsTheyAre) {
  const PrimitiveSamples s = warped(60, 0.2, 2.0);
  const Alignment a = alignTrials({s, s, s}, {});
  ASSERT_EQ(a.aligned.size(), 3u);
  EXPECT_NEAR(a.mean_duration, 2.0, 1e-12);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.cost[k], 0, 1e-12);
    ASSERT_EQ(a.aligned[k].size(), s.size());
    for (std::size_t j = 0; j < s.size(); ++j) {
      EXPECT_NEAR(a.aligned[k].t[j], s.t[j], 1e-12);
      EXPECT_TRUE(testing::posesNear(a.aligned[k].T_ref_x[j], s.T_ref_x[j], 1e-12, 1e-9));
    }
  }
}

TEST(AlignTrials, PicksTheMedoidAndWarpsOntoIt) {
  // Five warped copies offset along x by -2..2 mm; the unshifted one is the medoid.
  const double offsets[] = {0.001, -0.002, 0.0, 0.002, -0.001};
  const double warps[] = {0.4, -0.3, 0.1, -0.5, 0.25};
  const std::size_t sizes[] = {70, 90, 80, 60, 100};
  std::vector<PrimitiveSamples> trials;
  double mean = 0;
  for (int k = 0; k < 5; ++k) {
    PrimitiveSamples s = warped(sizes[k], warps[k], 0.05 * double(sizes[k] - 1));
    for (auto& T : s.T_ref_x) T.translation().x() += offsets[k];
    mean += s.t.back() / 5;
    trials.push_back(s);
  }
  const Alignment a = alignTrials(trials, {0.3, 0.01});
  EXPECT_EQ(a.reference, 2);
  EXPECT_NEAR(a.mean_duration, mean, 1e-12);
  EXPECT_EQ(a.cost[2], 0.0);
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(a.aligned[k].size(), trials[2].size());
    EXPECT_NEAR(a.aligned[k].t.front(), 0, 1e-12);
    EXPECT_NEAR(a.aligned[k].t.back(), a.mean_duration, 1e-12);
  }
}

TEST(AlignTrials, WarpsEveryTrialOntoTheReferencePhase) {
  const double warps[] = {0.4, -0.3, 0.1, -0.5, 0.25};
  const std::size_t sizes[] = {70, 90, 80, 60, 100};
  std::vector<PrimitiveSamples> trials;
  for (int k = 0; k < 5; ++k) trials.push_back(warped(sizes[k], warps[k], 0.05 * double(sizes[k] - 1)));
  const Alignment a = alignTrials(trials, {0.3, 0.01});
  ASSERT_GE(a.reference, 0);
  const PrimitiveSamples& ref = trials[a.reference];
  for (int k = 0; k < 5; ++k) {
    // Tolerance: one sample's motion of the trial (DTW matches whole samples).
    double step_p = 0, step_r = 0;
    for (std::size_t i = 1; i < trials[k].size(); ++i) {
      const geom::PoseError e = geom::poseError(trials[k].T_ref_x[i - 1], trials[k].T_ref_x[i]);
      step_p = std::max(step_p, e.translation);
      step_r = std::max(step_r, e.rotation);
    }
    for (std::size_t j = 0; j < ref.size(); ++j) {
      const geom::PoseError e = geom::poseError(a.aligned[k].T_ref_x[j], ref.T_ref_x[j]);
      EXPECT_LE(e.translation, step_p) << "trial " << k << " sample " << j;
      EXPECT_LE(e.rotation, step_r) << "trial " << k << " sample " << j;
    }
  }
}

}  // namespace
}  // namespace stentsew::demo
