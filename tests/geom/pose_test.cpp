#include "geom/pose.hpp"

#include <gtest/gtest.h>

#include <random>

#include "support/geom_checks.hpp"

namespace stentsew::geom {
namespace {

using testing::posesNear;
using testing::randomPose;

TEST(Pose, CompositionAndInverse) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 1000; ++i) {
    const Pose T_a_b = randomPose(rng, 1.0), T_b_c = randomPose(rng, 1.0);
    const Pose T_a_c = T_a_b * T_b_c;
    EXPECT_TRUE(posesNear(T_a_c * T_b_c.inverse(), T_a_b, 1e-12, 1e-12));
    EXPECT_TRUE(posesNear(T_a_b.inverse() * T_a_c, T_b_c, 1e-12, 1e-12));
    EXPECT_TRUE(posesNear(T_a_b * T_a_b.inverse(), Pose::Identity(), 1e-12, 1e-12));
    // A point expressed in c, moved to a, two ways.
    const Eigen::Vector3d p_c(0.1, -0.2, 0.3);
    EXPECT_LT((T_a_c * p_c - T_a_b * (T_b_c * p_c)).norm(), 1e-12);
  }
}

TEST(Pose, QuaternionRoundTripIsCanonical) {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 2000; ++i) {
    const Pose T = randomPose(rng, 0.5);
    const Eigen::Vector4d q = quaternionWxyz(T.linear());
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_TRUE(posesNear(poseFromPQ(T.translation(), q), T, 1e-15, 1e-9));
    // q and -q are the same rotation.
    EXPECT_TRUE(posesNear(poseFromPQ(T.translation(), -q), T, 1e-15, 1e-9));
  }
}

TEST(Pose, QuaternionOrderIsWFirst) {
  // 90 degrees about z: q = (cos 45, 0, 0, sin 45).
  const Pose T = poseFromPQ({1, 2, 3}, {std::sqrt(0.5), 0, 0, std::sqrt(0.5)});
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(Pose, RejectsBadQuaternions) {
  EXPECT_THROW(poseFromPQ({0, 0, 0}, {0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(poseFromPQ({0, 0, 0}, {2, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(poseFromPQ({0, NAN, 0}, {1, 0, 0, 0}), std::invalid_argument);
}

TEST(Pose, LogExpRoundTrip) {
  std::mt19937_64 rng(13);
  for (int i = 0; i < 1000; ++i) {
    const Pose T = randomPose(rng, 2.0);
    EXPECT_TRUE(posesNear(poseExp(poseLog(T)), T, 1e-12, 1e-9));
  }
}

TEST(Pose, InterpolateEndpointsAndMidpoint) {
  const Pose A = makePose(Eigen::Matrix3d::Identity(), {0, 0, 0});
  const Pose B = makePose(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                          {2, 0, 0});
  EXPECT_TRUE(posesNear(interpolate(A, B, 0), A, 1e-12, 1e-12));
  EXPECT_TRUE(posesNear(interpolate(A, B, 1), B, 1e-12, 1e-12));
  const Pose M = interpolate(A, B, 0.5);
  EXPECT_NEAR(poseError(A, M).rotation, 0.5, 1e-12);
  EXPECT_NEAR(M.translation().x(), 1.0, 1e-12);
}

// A running mean (gain 1/n) of poses whose rotations are orthonormal only to ~1e-4 (as a
// solver returns them) stays a rotation near theirs: it drifted away without normalising.
TEST(Pose, RunningMeanOfSlightlyNonOrthonormalRotationsStaysARotation) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n(0, 1e-4);
  const Pose T = randomPose(rng, 1.0);
  Pose mean = T;
  for (int k = 2; k <= 300; ++k) {
    Pose S = T;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) S.linear()(i, j) += n(rng);
    mean = interpolate(mean, S, 1.0 / k);
  }
  EXPECT_TRUE(testing::isRotation(mean.linear(), 1e-9));
  EXPECT_LT(poseError(mean, T).rotation, 1e-3);
}

// Perturbations in +-pairs about a pose average back to it; the mean is left-invariant
// (mean(T * X_i) = T * mean(X_i)); a quaternion's sign does not matter.
TEST(Pose, MeanOfSymmetricPerturbationsIsTheCentre) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> n(0, 0.2);
  for (int k = 0; k < 50; ++k) {
    const Pose C = randomPose(rng, 1.0);
    std::vector<Pose> poses;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d w(n(rng), n(rng), n(rng)), p(n(rng), n(rng), n(rng));
      poses.push_back(C * makePose(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix(), p));
      poses.push_back(C * makePose(Eigen::AngleAxisd(-w.norm(), w.normalized()).toRotationMatrix(), -p));
    }
    const Pose M = meanPose(poses);
    EXPECT_TRUE(posesNear(M, C, 1e-12, 1e-9));
    const Pose T = randomPose(rng, 1.0);
    std::vector<Pose> moved;
    for (const Pose& P : poses) moved.push_back(T * P);
    EXPECT_NEAR((meanPose(moved).linear() - (T * M).linear()).norm(), 0, 1e-9);
  }
  EXPECT_TRUE(posesNear(meanPose({Pose::Identity()}), Pose::Identity(), 1e-15, 1e-15));
}

TEST(Pose, FrameFromZXIsRightHanded) {
  const Eigen::Matrix3d R = frameFromZX({0, 0, 2}, {1, 0, 1});
  EXPECT_TRUE(testing::isRotation(R));
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d::UnitY()));
}

}  // namespace
}  // namespace stentsew::geom
