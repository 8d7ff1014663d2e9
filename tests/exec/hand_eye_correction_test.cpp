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
  for (int i = 0; i < 3; ++i) xi[i] = p * n(rng), xi[3 + i] = r * n(rng);  // [rho, omega]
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

// The rotation of a rigid base error is the same at every pose; what the camera sees of a
// body's orientation is off by an error fixed for each pose (the view). E, with a gain
// floor, ends with the last pose's error; the mean rotation averages the errors of all
// the poses, and predictRotation puts the body's orientation through it.
TEST(HandEyeCorrection, MeanRotationAveragesTheViewsOfManyPoses) {
  std::mt19937 rng(5);
  const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_err = randomPose(rng, 0.002, 0.017);
  const geom::Pose T_c_r_true = T_c_r * T_err;
  const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0);
  HandEyeCorrection c(T_c_r, 0.01);
  const double view_sigma = 0.1 * M_PI / 180;  // rad per axis, fixed per pose
  const int poses = 25, frames = 200;
  geom::Pose T_r_ee, view;
  for (int p = 0; p < poses; ++p) {
    T_r_ee = randomPose(rng, 0.3, 0.5);
    view = randomPose(rng, 0.0, view_sigma);
    for (int k = 0; k < frames; ++k)
      c.addObservation(view * randomPose(rng, 2e-4, 0.2 * view_sigma) * T_c_r_true * T_r_ee * T_ee_b, T_r_ee, T_ee_b);
  }
  ASSERT_EQ(c.samples(), poses * frames);
  const Eigen::Matrix3d R_true = (T_c_r_true * T_c_r.inverse()).linear();
  const double mean_err = Eigen::AngleAxisd(c.meanRotation().toRotationMatrix() * R_true.transpose()).angle();
  const double last_err = Eigen::AngleAxisd(c.E().linear() * R_true.transpose()).angle();
  // E ends with the last view (its 200 frames weigh 1 - 0.99^200 = 87 %); the mean is off
  // by view_sigma * sqrt(3 / poses) RMS (0.035 deg): within 3 of those.
  const double e_to_last_view = Eigen::AngleAxisd(c.E().linear() * (view.linear() * R_true).transpose()).angle();
  EXPECT_LT(e_to_last_view, 0.35 * view_sigma * std::sqrt(3.0));
  EXPECT_LT(mean_err, 3 * view_sigma * std::sqrt(3.0 / poses));
  EXPECT_LT(mean_err, 0.6 * last_err);
  // Predicted with the mean rotation, the body's orientation is the true one as well.
  const Eigen::Matrix3d R_c_b = c.predictRotation(T_r_ee, T_ee_b);
  EXPECT_LT(Eigen::AngleAxisd(R_c_b * (T_c_r_true * T_r_ee * T_ee_b).linear().transpose()).angle(),
            3 * view_sigma * std::sqrt(3.0 / poses));
  // reset() forgets it.
  c.reset();
  EXPECT_TRUE(c.meanRotation().isApprox(Eigen::Quaterniond::Identity()));
}

// predictPosition: exact for noise-free views of a rigid error, at any point on the
// flange; with a position error fixed per pose (the view) it averages the poses' errors,
// and the arm's repeatability, which the encoders do not see, is what it cannot know.
TEST(HandEyeCorrection, PredictPositionAveragesTheViewsOfManyPoses) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 10; ++trial) {
    const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_c_r_true = T_c_r * randomPose(rng, 0.002, 0.017);
    const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0), T_ee_x = randomPose(rng, 0.1, 1.0);
    HandEyeCorrection exact(T_c_r, 0.01), viewed(T_c_r, 0.01);
    const double view_sigma = 1e-4;  // m per axis, fixed per pose
    const int poses = 30, frames = 50;
    for (int p = 0; p < poses; ++p) {
      const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
      const geom::Pose view = randomPose(rng, view_sigma, 0.0);
      for (int k = 0; k < frames; ++k) {
        exact.addObservation(T_c_r_true * T_r_ee * T_ee_b, T_r_ee, T_ee_b);
        viewed.addObservation(view * T_c_r_true * T_r_ee * T_ee_b, T_r_ee, T_ee_b);
      }
    }
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    const Eigen::Vector3d truth = (T_c_r_true * T_r_ee * T_ee_x).translation();
    EXPECT_LT((exact.predictPosition(T_r_ee, T_ee_x) - truth).norm(), 1e-9);
    // The mean of 30 views: view_sigma * sqrt(3 / 30) = 0.032 mm RMS; 3 of those.
    EXPECT_LT((viewed.predictPosition(T_r_ee, T_ee_b) - (T_c_r_true * T_r_ee * T_ee_b).translation()).norm(),
              3 * view_sigma * std::sqrt(3.0 / poses));
  }
  // Before any sample: the model's position.
  const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_r_ee = randomPose(rng, 0.3, 0.5);
  EXPECT_LT((HandEyeCorrection(T_c_r, 0.01).predictPosition(T_r_ee, geom::Pose::Identity()) -
             (T_c_r * T_r_ee).translation()).norm(), 1e-12);
}

// Commanding with the rigid fit: each pose's view is off by a fixed error. E (gain floor
// 0.01) ends with the last view's error, so the flange it commands puts the tool off by
// it; the run's rigid fit averages the views; rigid_weight w commands with E moved that
// far towards it.
TEST(HandEyeCorrection, RigidWeightCommandsWithTheRunsFit) {
  std::mt19937 rng(7);
  const double view_sigma = 2e-4;  // m per axis, fixed per pose
  const int poses = 40, frames = 150;
  double e0 = 0, e1 = 0, eh = 0, ehalf_expected = 0;
  const int trials = 10;
  for (int trial = 0; trial < trials; ++trial) {
    const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_c_r_true = T_c_r * randomPose(rng, 0.002, 0.017);
    const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0);
    HandEyeCorrection running(T_c_r, 0.01), rigid(T_c_r, 0.01, {}, 1.0), half(T_c_r, 0.01, {}, 0.5);
    geom::Pose view;
    for (int p = 0; p < poses; ++p) {
      const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
      view = randomPose(rng, view_sigma, 0.0);
      for (int k = 0; k < frames; ++k)
        for (HandEyeCorrection* c : {&running, &rigid, &half})
          c->addObservation(view * T_c_r_true * T_r_ee * T_ee_b, T_r_ee, T_ee_b);
    }
    EXPECT_LT(geom::poseError(half.commandE(), geom::interpolate(half.E(), half.rigidE(), 0.5)).translation, 1e-12);
    EXPECT_LT(geom::poseError(running.commandE(), running.E()).translation, 1e-12);
    // predict and predictRigid: the model with commandE and with rigidE.
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    EXPECT_LT(geom::poseError(half.predict(T_r_ee, T_ee_b), half.commandE() * T_c_r * T_r_ee * T_ee_b).translation, 1e-12);
    EXPECT_LT(geom::poseError(half.predictRigid(T_r_ee, T_ee_b), half.rigidE() * T_c_r * T_r_ee * T_ee_b).translation,
              1e-12);
    EXPECT_LT(geom::poseError(rigid.predict(T_r_ee, T_ee_b), rigid.predictRigid(T_r_ee, T_ee_b)).translation, 1e-12);
    EXPECT_EQ(half.rigidWeight(), 0.5);
    // The body commanded to a target near the last pose: where the true arm puts it.
    const geom::Pose target = T_c_r_true * randomPose(rng, 0.3, 0.5) * T_ee_b;
    const auto miss = [&](const HandEyeCorrection& c) -> Eigen::Vector3d {
      return (T_c_r_true * c.flangeFor(target, T_ee_b) * T_ee_b).translation() - target.translation();
    };
    e0 += miss(running).squaredNorm();
    e1 += miss(rigid).squaredNorm();
    eh += miss(half).squaredNorm();
    ehalf_expected += (0.5 * miss(running) + 0.5 * miss(rigid)).squaredNorm();
  }
  const double rms0 = std::sqrt(e0 / trials), rms1 = std::sqrt(e1 / trials), rmsh = std::sqrt(eh / trials);
  // E: the last view's error (view_sigma * sqrt(3) = 0.35 mm RMS, less its 150 frames' 78 %
  // weight); the fit: the mean of 40 views, view_sigma * sqrt(3 / 40) = 0.055 mm RMS.
  EXPECT_GT(rms0, 0.5 * view_sigma * std::sqrt(3.0));
  EXPECT_LT(rms1, 2 * view_sigma * std::sqrt(3.0 / poses));
  EXPECT_NEAR(rmsh, std::sqrt(ehalf_expected / trials), 1e-6);
  EXPECT_LT(rmsh, 0.7 * rms0);
}

}  // namespace
// A view far from the prediction (a garbage pose) is left out once the gate is armed; a
// lasting change opens the gate after max_rejections views and E follows it.
TEST(HandEyeCorrection, GateLeavesOutOutliersAndFollowsALastingChange) {
  std::mt19937 rng(5);
  const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_err = randomPose(rng, 0.002, 0.017);
  const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0);
  CorrectionGate gate;
  gate.min_samples = 5;
  gate.max_rejections = 4;
  HandEyeCorrection c(T_c_r, 0.1, gate);
  for (int k = 0; k < 10; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    EXPECT_TRUE(c.addObservation(T_c_r * T_err * T_r_ee * T_ee_b, T_r_ee, T_ee_b));
  }
  const geom::Pose E = c.E();
  // Outliers (5 mm, or 3 deg about the body) are left out and do not move E.
  for (int k = 0; k < 3; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    const geom::Pose seen = T_c_r * T_err * T_r_ee * T_ee_b;
    geom::Pose shifted = seen;
    shifted.translation() += Eigen::Vector3d(0.005, 0, 0);
    geom::Pose turned = seen;
    turned.linear() = seen.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
    EXPECT_FALSE(c.addObservation(k % 2 ? shifted : turned, T_r_ee, T_ee_b));
    EXPECT_EQ(c.rejectedInARow(), k + 1);
  }
  EXPECT_LT(geom::poseError(c.E(), E).translation, 1e-15);
  // A good view resets the count.
  const geom::Pose q = randomPose(rng, 0.3, 0.5);
  EXPECT_TRUE(c.addObservation(T_c_r * T_err * q * T_ee_b, q, T_ee_b));
  EXPECT_EQ(c.rejectedInARow(), 0);
  // A lasting change of the registration (10 mm): rejected max_rejections - 1 times, then
  // E restarts and predicts the new base exactly.
  geom::Pose T_err2 = T_err;
  T_err2.translation() += Eigen::Vector3d(0, 0.01, 0);
  int rejected = 0;
  for (int k = 0; k < 8; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    if (!c.addObservation(T_c_r * T_err2 * T_r_ee * T_ee_b, T_r_ee, T_ee_b)) ++rejected;
  }
  EXPECT_EQ(rejected, gate.max_rejections - 1);
  const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
  EXPECT_LT(geom::poseError(c.predict(T_r_ee, T_ee_b), T_c_r * T_err2 * T_r_ee * T_ee_b).translation, 1e-9);
}

// A held garbage view can come first (the run's first second): E is made of it and rejects
// the good views after it. Those agree among themselves, and once they do over more of the
// arm's motion than E's views they take over. A garbage view never does once E's views span
// the arm's motion: not one that lasts while the arm moves, not one held while it keeps still
// (however long), not garbage that does not agree with itself.
TEST(HandEyeCorrection, AGarbageViewThatCameFirstGivesWayToViewsThatAgreeOverMotion) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  CorrectionGate gate{10, 0.0012, 0.4 * M_PI / 180, 0, 40, 0.02, 5 * M_PI / 180, 10};
  const geom::Pose T_b_x(Eigen::Translation3d(0, 0, 0.1));  // the tool, 0.1 m beyond the adaptor
  for (int trial = 0; trial < 10; ++trial) {
    const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_err = randomPose(rng, 0.002, 0.017);
    const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0);
    // Garbage: the adaptor seen turned by 1 deg (about a random axis) and the tool 1.9 mm off.
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Matrix3d R_g = Eigen::AngleAxisd(M_PI / 180, axis).toRotationMatrix();
    const Eigen::Vector3d x = T_b_x.translation();
    const geom::Pose G =
        geom::makePose(R_g, 0.0019 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() - (R_g * x - x));
    // Good views scatter by 0.1 mm and 0.02 deg per axis about the adaptor.
    auto seen = [&](const geom::Pose& T_r_ee) { return T_c_r * T_err * T_r_ee * T_ee_b * randomPose(rng, 1e-4, 3.5e-4); };
    auto garbage = [&](const geom::Pose& T_r_ee) { return seen(T_r_ee) * G; };
    auto toolError = [&](const HandEyeCorrection& c, const geom::Pose& T_r_ee) {
      return geom::poseError(c.predict(T_r_ee, T_ee_b * T_b_x), T_c_r * T_err * T_r_ee * T_ee_b * T_b_x);
    };
    HandEyeCorrection c(T_c_r, 0.05, gate, 0.5);
    const geom::Pose q0 = randomPose(rng, 0.3, 0.5);
    for (int k = 0; k < 20; ++k) EXPECT_TRUE(c.addObservation(garbage(q0), q0, T_ee_b, T_b_x));
    EXPECT_GT(toolError(c, q0).translation, 0.0017);
    // The good views at the same pose are rejected, for as long as the arm keeps still.
    for (int k = 0; k < 300; ++k) EXPECT_FALSE(c.addObservation(seen(q0), q0, T_ee_b, T_b_x));
    EXPECT_EQ(c.switches(), 0);
    EXPECT_EQ(c.rejectedInARow(), 300);
    // The arm moves 30 mm: the first good view there completes the challenger's 40 over motion.
    geom::Pose q1 = q0;
    q1.translation() += 0.03 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    EXPECT_TRUE(c.addObservation(seen(q1), q1, T_ee_b, T_b_x));
    EXPECT_EQ(c.switches(), 1);
    EXPECT_EQ(c.rejectedInARow(), 0);
    EXPECT_LT(toolError(c, q1).translation, 0.0003);
    for (int k = 0; k < 20; ++k) EXPECT_TRUE(c.addObservation(seen(q1), q1, T_ee_b, T_b_x));
    EXPECT_LT(toolError(c, q1).translation, 0.0003);
    EXPECT_LT(toolError(c, q0).translation, 0.0003);

    // Good views over the arm's motion (0.1 m): E's views now span more than any garbage.
    for (int k = 0; k < 100; ++k) {
      geom::Pose q = q1;
      q.translation() += 0.001 * k * Eigen::Vector3d::UnitX();
      EXPECT_TRUE(c.addObservation(seen(q), q, T_ee_b, T_b_x));
    }
    // A garbage view that lasts while the arm moves 40 mm and turns 10 deg: rejected, E stays.
    const geom::Pose E = c.E();
    for (int k = 0; k < 200; ++k) {
      geom::Pose q = q1;
      q.translation() += 0.0002 * k * Eigen::Vector3d::UnitY();
      q.linear() = q1.linear() * Eigen::AngleAxisd(0.05 * M_PI / 180 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      EXPECT_FALSE(c.addObservation(garbage(q), q, T_ee_b, T_b_x));
    }
    EXPECT_EQ(c.switches(), 1);
    EXPECT_LT(geom::poseError(c.E(), E).translation, 1e-15);
    // A garbage view held while the arm keeps still: rejected throughout, E stays.
    for (int k = 0; k < 2000; ++k) EXPECT_FALSE(c.addObservation(garbage(q1), q1, T_ee_b, T_b_x));
    EXPECT_EQ(c.switches(), 1);
    EXPECT_LT(geom::poseError(c.E(), E).translation, 1e-15);
    // Garbage that changes with the view while the arm moves (a different error every 5
    // frames, over 0.1 m of motion): it never agrees, and E stays.
    for (int k = 0; k < 400; ++k) {
      const geom::Pose q = randomPose(rng, 0.3, 0.5);
      const geom::Pose Gk = geom::makePose(Eigen::AngleAxisd(M_PI / 180, axis).toRotationMatrix() *
                                               Eigen::AngleAxisd((k / 5) * 0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                           0.0019 * Eigen::Vector3d(std::cos(k / 5), std::sin(k / 5), 0));
      c.addObservation(seen(q) * Gk, q, T_ee_b, T_b_x);
    }
    EXPECT_EQ(c.switches(), 1);
    EXPECT_LT(geom::poseError(c.E(), E).translation, 1e-15);
  }
}

// The gate judges a view where the error matters: a frame x rigid on the body (the tool,
// 0.1 m beyond the adaptor). A 0.5 deg turn of the seen adaptor moves it by 0.5 mm but x by
// ~1 mm: within a 0.8 mm gate at the body, outside it at x.
TEST(HandEyeCorrection, GateJudgesTheErrorAtTheGivenFrame) {
  std::mt19937 rng(9);
  const geom::Pose T_c_r = randomPose(rng, 0.5, 1.0), T_err = randomPose(rng, 0.002, 0.017);
  const geom::Pose T_ee_b = randomPose(rng, 0.05, 1.0);
  const geom::Pose T_b_x(Eigen::Translation3d(0.1, 0, 0));
  CorrectionGate gate;
  gate.min_samples = 5;
  gate.position = 0.0008;
  gate.rotation = 0.02;  // the rotation alone passes
  HandEyeCorrection at_body(T_c_r, 0.1, gate), at_x(T_c_r, 0.1, gate);
  for (int k = 0; k < 8; ++k) {
    const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
    const geom::Pose seen = T_c_r * T_err * T_r_ee * T_ee_b;
    EXPECT_TRUE(at_body.addObservation(seen, T_r_ee, T_ee_b));
    EXPECT_TRUE(at_x.addObservation(seen, T_r_ee, T_ee_b, T_b_x));
  }
  const geom::Pose T_r_ee = randomPose(rng, 0.3, 0.5);
  geom::Pose seen = T_c_r * T_err * T_r_ee * T_ee_b;
  // Turned 0.5 deg about the body's z axis through a point 0.05 m from its origin along -x:
  // the body moves by 0.44 mm, x (0.15 m from the pivot) by 1.3 mm.
  const geom::Pose turn = geom::Pose(Eigen::Translation3d(-0.05, 0, 0)) *
                          geom::Pose(Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitZ())) *
                          geom::Pose(Eigen::Translation3d(0.05, 0, 0));
  seen = seen * turn;
  EXPECT_TRUE(at_body.addObservation(seen, T_r_ee, T_ee_b));
  EXPECT_FALSE(at_x.addObservation(seen, T_r_ee, T_ee_b, T_b_x));
}

}  // namespace stentsew::exec
