#include "learn/speed_ratio.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "support/gmm_samples.hpp"

namespace stentsew::learn {
namespace {

// The rule, written out independently from the header's table: first of the paper's cases
// that holds.
double expectedRatio(double t, double r) {
  if (t > 0.01 || r > 15) return 0.5;
  if ((t >= 0.005 && t <= 0.01) || (r >= 5 && r <= 15)) return 1.5;
  return 2.0;
}

TEST(SpeedRatio, PaperCasesInOrder) {
  // Each case alone, and the overlaps the paper's "or" leaves open.
  EXPECT_EQ(speedRatio(0.02, 1), 0.5);     // far translation spread
  EXPECT_EQ(speedRatio(0.001, 20), 0.5);   // large rotation spread overrides small translation
  EXPECT_EQ(speedRatio(0.007, 1), 1.5);    // medium translation, small rotation
  EXPECT_EQ(speedRatio(0.001, 10), 1.5);   // small translation, medium rotation
  EXPECT_EQ(speedRatio(0.001, 1), 2.0);    // both small: contact, slowest
  EXPECT_EQ(speedRatio(0, 0), 2.0);
  // Boundaries: the medium band is closed [low, high], as printed.
  EXPECT_EQ(speedRatio(0.01, 0), 1.5);
  EXPECT_EQ(speedRatio(std::nextafter(0.01, 1.0), 0), 0.5);
  EXPECT_EQ(speedRatio(0.005, 0), 1.5);
  EXPECT_EQ(speedRatio(std::nextafter(0.005, 0.0), 0), 2.0);
  EXPECT_EQ(speedRatio(0, 15), 1.5);
  EXPECT_EQ(speedRatio(0, std::nextafter(15.0, 20.0)), 0.5);
  EXPECT_EQ(speedRatio(0, 5), 1.5);
  EXPECT_EQ(speedRatio(0, std::nextafter(5.0, 0.0)), 2.0);
}

TEST(SpeedRatio, AgreesWithTheRuleOnAGrid) {
  for (double t = 0; t <= 0.02; t += 0.0005)
    for (double r = 0; r <= 25; r += 0.5)
      EXPECT_EQ(speedRatio(t, r), expectedRatio(t, r)) << t << " m, " << r << " deg";
}

TEST(SpeedRatio, ConfigurableThresholdsAndRatios) {
  SpeedRatioOptions o;
  o.translation_low = 0.001;
  o.translation_high = 0.002;
  o.rotation_low_deg = 1;
  o.rotation_high_deg = 2;
  o.slow = 3;
  o.medium = 1;
  o.fast = 0.25;
  EXPECT_EQ(speedRatio(0.0005, 0.5, o), 3);
  EXPECT_EQ(speedRatio(0.0015, 0.5, o), 1);
  EXPECT_EQ(speedRatio(0.0005, 1.5, o), 1);
  EXPECT_EQ(speedRatio(0.003, 0.5, o), 0.25);
  // Equal low and high: no medium band except the threshold itself.
  o.translation_low = o.translation_high = 0.002;
  EXPECT_EQ(speedRatio(0.002, 0.5, o), 1);
  EXPECT_EQ(speedRatio(0.0019, 0.5, o), 3);
}

TEST(SpeedRatio, RejectsBadInput) {
  EXPECT_THROW(speedRatio(-0.001, 1), std::invalid_argument);
  EXPECT_THROW(speedRatio(0.001, -1), std::invalid_argument);
  EXPECT_THROW(speedRatio(std::nan(""), 1), std::invalid_argument);
  EXPECT_THROW(speedRatio(0.001, INFINITY), std::invalid_argument);
  SpeedRatioOptions o;
  o.translation_low = 0.02;  // above high
  EXPECT_THROW(speedRatio(0.001, 1, o), std::invalid_argument);
  o = {};
  o.rotation_low_deg = -1;
  EXPECT_THROW(speedRatio(0.001, 1, o), std::invalid_argument);
  o = {};
  o.fast = 0;
  EXPECT_THROW(speedRatio(0.001, 1, o), std::invalid_argument);
}

// poseSpread against samples: RMS distance of sampled positions from their mean, and RMS
// rotation angle of sampled orientations exp([r]x) about the mean orientation.
TEST(PoseSpread, IsTheRmsDeviationOfSamples) {
  std::mt19937_64 rng(3);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(6, 6);
  C.topLeftCorner(3, 3) = testing::randomCovariance(rng, 3, 0.001, 0.004);     // m
  C.bottomRightCorner(3, 3) = testing::randomCovariance(rng, 3, 0.02, 0.08);   // rad
  C(0, 3) = C(3, 0) = 0.3 * std::sqrt(C(0, 0) * C(3, 3));                     // correlated
  const Eigen::MatrixXd L = C.llt().matrixL();
  std::normal_distribution<double> n01(0, 1);
  const int n = 200000;
  double sq_t = 0, sq_r = 0;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd z(6);
    for (int d = 0; d < 6; ++d) z[d] = n01(rng);
    const Eigen::VectorXd x = L * z;
    sq_t += x.head(3).squaredNorm();
    sq_r += x.tail(3).squaredNorm();  // |r| is the rotation angle of exp([r]x)
  }
  const PoseSpread s = poseSpread(C);
  EXPECT_NEAR(s.translation, std::sqrt(sq_t / n), 0.01 * s.translation);
  EXPECT_NEAR(s.rotation_deg, std::sqrt(sq_r / n) * 180 / M_PI, 0.01 * s.rotation_deg);
  EXPECT_THROW(poseSpread(Eigen::MatrixXd::Identity(5, 5)), std::invalid_argument);
  EXPECT_THROW(poseSpread(-Eigen::MatrixXd::Identity(6, 6)), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::learn
