// The slot over a stitch: a delivery seen from a poor view of the adaptor (its orientation
// off by 1 deg) still gives the slot within the position noise when the orientation comes
// from C's encoders, and the later good frames join the mean; with the orientation as seen
// the slot is off by the lever arm and every good frame is outside the gate.
#include "exec/slot_estimate.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geom/so3.hpp"

namespace stentsew::exec {
namespace {

geom::Pose randomPose(std::mt19937& rng, double p, double r) {
  std::normal_distribution<double> n(0, 1);
  geom::Vector6d xi;
  for (int i = 0; i < 3; ++i) xi[i] = p * n(rng), xi[3 + i] = r * n(rng);
  return geom::poseExp(xi);
}

struct Cell {
  geom::Pose T_c_r, T_c_r_true, T_ee_a, T_ee_m, T_m_s;
};

// The mandrel's adaptor 0.1 m from the slot, as in the default cell.
Cell cell(std::mt19937& rng) {
  Cell c;
  c.T_c_r = randomPose(rng, 0.5, 1.0);
  c.T_c_r_true = c.T_c_r * randomPose(rng, 0.002, 0.017);
  c.T_ee_a = geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.03));
  c.T_ee_m = geom::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.06));
  c.T_m_s = geom::makePose(geom::expSO3(Eigen::Vector3d(0, M_PI / 2, 0)), Eigen::Vector3d(0.015, 0, 0.07));
  return c;
}

// C's correction after views of several deliveries (noise-free: its mean rotation is the
// base error's).
HandEyeCorrection trainedCorrection(const Cell& c, std::mt19937& rng) {
  HandEyeCorrection corr(c.T_c_r, 0.01);
  for (int k = 0; k < 20; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    corr.addObservation(c.T_c_r_true * T_r_ee * c.T_ee_a, T_r_ee, c.T_ee_a);
  }
  return corr;
}

// One stitch's scene: a cell, C's correction trained at other poses, C's flange pose for
// the stitch, the adaptor and the slot where they truly are.
struct StitchScene {
  Cell c;
  HandEyeCorrection corr;
  geom::Pose T_r_ee, T_c_a, T_c_s_true;
};

StitchScene stitchScene(std::mt19937& rng) {
  StitchScene s;
  s.c = cell(rng);
  s.corr = trainedCorrection(s.c, rng);
  s.T_r_ee = randomPose(rng, 0.3, 0.5);
  s.T_c_a = s.c.T_c_r_true * s.T_r_ee * s.c.T_ee_a;
  s.T_c_s_true = s.T_c_a * s.c.T_ee_a.inverse() * s.c.T_ee_m * s.c.T_m_s;
  return s;
}

TEST(SlotEstimate, APoorViewAtTheDeliveryDoesNotHoldTheSlotOff) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const StitchScene scene = stitchScene(rng);
    const Cell& c = scene.c;
    const HandEyeCorrection& corr = scene.corr;
    const geom::Pose &T_r_ee = scene.T_r_ee, &T_c_a = scene.T_c_a, &T_c_s_true = scene.T_c_s_true;
    // The delivery's view: the adaptor's position right, its orientation 1 deg off.
    geom::Pose poor = T_c_a;
    poor.linear() = geom::expSO3(Eigen::Vector3d(1, 0.5, 0).normalized() * M_PI / 180) * T_c_a.linear();
    std::normal_distribution<double> n(0, 2e-5);

    SlotEstimate slot(c.T_ee_a, c.T_ee_m);
    EXPECT_FALSE(slot.measuring());
    EXPECT_FALSE(slot.add(T_c_a, T_r_ee, corr));  // before a delivery
    slot.start(c.T_m_s, poor, T_r_ee, corr);
    EXPECT_LT(geom::poseError(slot.T_c_s(), T_c_s_true).translation, 1e-9);
    EXPECT_LT(geom::poseError(slot.T_c_s_delivered(), T_c_s_true).rotation, 1e-9);
    for (int k = 0; k < 50; ++k) {
      geom::Pose seen = T_c_a;
      seen.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
      EXPECT_TRUE(slot.add(seen, T_r_ee, corr));
    }
    EXPECT_EQ(slot.frames(), 50);
    EXPECT_LT(geom::poseError(slot.T_c_s(), T_c_s_true).translation, 2e-5);

    // The orientation as seen: the slot 0.1 m beyond the adaptor is up to 1.7 mm off (as the
    // axis of the 1 deg lies to the lever), and the good frames disagree with it by more than
    // the gate.
    SlotEstimate seen_only(c.T_ee_a, c.T_ee_m, {0.001, 0.5 * M_PI / 180, false});
    seen_only.start(c.T_m_s, poor, T_r_ee, corr);
    EXPECT_GT(geom::poseError(seen_only.T_c_s(), T_c_s_true).translation, 0.5e-3);
    EXPECT_FALSE(seen_only.add(T_c_a, T_r_ee, corr));
    EXPECT_EQ(seen_only.frames(), 0);
  }
}

TEST(SlotEstimate, GatesFramesAndStops) {
  std::mt19937 rng(9);
  const Cell c = cell(rng);
  const HandEyeCorrection corr = trainedCorrection(c, rng);
  const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
  const geom::Pose T_c_a = c.T_c_r_true * T_r_ee * c.T_ee_a;
  SlotEstimate slot(c.T_ee_a, c.T_ee_m, {0.001, 0.5 * M_PI / 180, true, 0.0});  // positions as seen
  slot.start(c.T_m_s, T_c_a, T_r_ee, corr);
  geom::Pose hidden = T_c_a;  // a partly hidden adaptor seen 2 mm off
  hidden.translation() += Eigen::Vector3d(0.002, 0, 0);
  EXPECT_FALSE(slot.add(hidden, T_r_ee, corr));
  geom::Pose near = T_c_a;
  near.translation() += Eigen::Vector3d(0.0004, 0, 0);
  EXPECT_TRUE(slot.add(near, T_r_ee, corr));
  EXPECT_TRUE(slot.add(T_c_a, T_r_ee, corr));
  // The mean of the two accepted frames; the delivery's view only gated them.
  EXPECT_NEAR((slot.T_c_m().translation() - (T_c_a * c.T_ee_a.inverse() * c.T_ee_m).translation()).norm(), 0.0002, 1e-9);
  // Without a flange pose (joints not known at that exposure) the orientation is as seen.
  geom::Pose turned = T_c_a;
  turned.linear() = geom::expSO3(Eigen::Vector3d(0, 0, 0.3 * M_PI / 180)) * T_c_a.linear();
  EXPECT_NEAR(geom::poseError(slot.mandrel(turned, std::nullopt, corr), turned * c.T_ee_a.inverse() * c.T_ee_m).rotation,
              0, 1e-12);
  slot.stop();
  EXPECT_FALSE(slot.measuring());
  EXPECT_FALSE(slot.add(T_c_a, T_r_ee, corr));
  EXPECT_EQ(slot.frames(), 0);
}

// A view whose adaptor position is off by a fixed error for the whole stitch: the slot is
// off by (1 - w) of it with the encoders' weight w, the correction having learnt C's base
// error from other poses; by all of it as seen.
TEST(SlotEstimate, EncodersShareTheViewsPositionError) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 10; ++trial) {
    const StitchScene sc = stitchScene(rng);
    const Eigen::Vector3d bias = 1e-4 * Eigen::Vector3d(1, -2, 2).normalized();
    const geom::Pose view = geom::makePose(sc.T_c_a.linear(), sc.T_c_a.translation() + bias);
    for (const double w : {0.0, 0.5, 0.8}) {
      SlotEstimate slot(sc.c.T_ee_a, sc.c.T_ee_m, {0.001, 0.5 * M_PI / 180, true, w});
      slot.start(sc.c.T_m_s, view, sc.T_r_ee, sc.corr);
      for (int k = 0; k < 20; ++k) EXPECT_TRUE(slot.add(view, sc.T_r_ee, sc.corr));
      EXPECT_NEAR((slot.T_c_s().translation() - sc.T_c_s_true.translation()).norm(), (1 - w) * bias.norm(), 1e-9) << w;
    }
  }
}

}  // namespace
}  // namespace stentsew::exec
