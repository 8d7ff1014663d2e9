// The look-and-move correction recovers a rigid base error exactly from noise-free views,
// averages noisy ones, and then commands the flange that puts the tool where it must be.
#include "exec/hand_eye_correction.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geom/so3.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::exec {
namespace {

geom::Pose randomPose(std::mt19937& rng, double p, double r) {
  std::normal_distribution<double> n(0, 1);
  geom::Vector6d xi;
  for (int i = 0; i < 3; ++i) xi[i] = r * n(rng), xi[3 + i] = p * n(rng);
  return geom::poseExp(xi);
}

TEST(HandEyeCorrection, RecoversABaseErrorAndCommandsTheTrueFlange) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0);        // nominal base in the camera
    const geom::Pose T_err = randomPose(rng, 0.002, 0.017);     // the base's registration error (in r)
    const geom::Pose T_c_r_true = T_c_r * T_err;
    const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0), T_ee_x = randomPose(rng, 0.1, 1.0);
    HandEyeCorrection c(T_c_r, 0.0);
    for (int k = 0; k < 5; ++k) {
      const geom::Pose T_r_ee = randomPose(rng, 0.4, 1.0);
      c.addObservation(T_c_r_true * T_r_ee * T_ee_b, T_r_ee, T_ee_b);
    }
    EXPECT_EQ(c.samples(), 5);
    // E = T_c_r_true * inverse(T_c_r), whatever the flange poses were.
    EXPECT_LT(geom::poseError(c.E(), T_c_r_true * T_c_r.inverse()).translation, 1e-12);
    // The commanded flange puts x exactly at the target on the true arm.
    const geom::Pose target = randomPose(rng, 0.5, 1.0);
    const geom::Pose T_r_ee = c.flangeFor(target, T_ee_x);
    const geom::PoseError e = geom::poseError(T_c_r_true * T_r_ee * T_ee_x, target);
    EXPECT_LT(e.translation, 1e-12);
    EXPECT_LT(e.rotation, 1e-12);
    EXPECT_LT(geom::poseError(c.predict(T_r_ee, T_ee_x), target).translation, 1e-12);
  }
}

TEST(HandEyeCorrection, AveragesNoisyObservations) {
  std::mt19937 rng(4);
  const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_err = randomPose(rng, 0.002, 0.017);
  const geom::Pose T_ee_b = geom::Pose::Identity();
  HandEyeCorrection c(T_c_r, 0.0);  // 1/n gain: the running mean
  const double sigma = 1e-4;        // m per axis on the seen pose
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    c.addObservation(randomPose(rng, sigma, 0.0) * T_c_r * T_err * T_r_ee, T_r_ee, T_ee_b);
  }
  const double err = geom::poseError(c.E(), T_c_r * T_err * T_c_r.inverse()).translation;
  // The mean of n samples: sigma * sqrt(3 / n) = 8.7 um RMS; 4 sigma.
  EXPECT_LT(err, 4 * sigma * std::sqrt(3.0 / n));
  EXPECT_GT(err, 0.0);
}

}  // namespace
}  // namespace stentsew::exec
