// The simulated arm's physics: set-points reached within the lag, limits never exceeded,
// the ramp lag of the second-order tracking, and the repeatability statistics.
#include "sim/sim_arm.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cell/io.hpp"
#include "robot/kinematics.hpp"
#include "sim_fixtures.hpp"

namespace stentsew::sim {
namespace {

class SimArmTest : public ::testing::Test {
 protected:
  cell::CellConfig cell = cell::readCellConfig(test::defaultCellFile());
  const robot::RobotModel& model = cell.armA().model;
  robot::JointLimits lim = model.limits();
  Eigen::VectorXd randomConfig(std::mt19937& rng, double margin = 0.0) {
    Eigen::VectorXd q(model.dof());
    for (int i = 0; i < q.size(); ++i) {
      std::uniform_real_distribution<double> u(lim.lower[i] + margin, lim.upper[i] - margin);
      q[i] = u(rng);
    }
    return q;
  }
};

// Gentle moves (no saturation): after the reference ramp (speed v_i per joint) stops, the
// linear critically damped error is e_i(t) = (v_i / w)(2 + w t) e^{-w t} with rate
// -v_i (1 + w t) e^{-w t}; the arm reports reached when every |e_i| <= 1e-4 rad and
// |de_i/dt| <= 1e-3 rad/s. The measured time matches that analytic time.
TEST_F(SimArmTest, SetPointsAreReachedWithinTheLag) {
  std::mt19937 rng(5);
  SimArmOptions o;
  SimArm arm(model, cell.armA().q_home, o, 1);
  const double dt = 0.001, w = o.bandwidth;
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::VectorXd q = cell.armA().q_home + 0.3 * (randomConfig(rng, 0.3) - cell.armA().q_home) / 3;
    const double duration = 2.0 + 0.5 * trial;
    const Eigen::VectorXd v = (q - arm.reference()).cwiseAbs() / duration;
    arm.setTarget(q, duration);
    for (double t = 0; t < duration - 1e-9; t += dt) arm.step(dt);
    EXPECT_TRUE(arm.moving());
    double expected = 0;
    for (int i = 0; i < q.size(); ++i)
      for (double t = 0; t < 1.0; t += 1e-4) {
        const double e = v[i] / w * (2 + w * t) * std::exp(-w * t);
        const double de = v[i] * (1 + w * t) * std::exp(-w * t);
        if (e <= o.settle_tolerance && de <= 1e-3) {
          expected = std::max(expected, t);
          break;
        }
      }
    double reached = -1;
    for (double s = 0; s < 2.0; s += dt) {
      arm.step(dt);
      if (!arm.moving()) {
        reached = s + dt;
        break;
      }
    }
    ASSERT_GE(reached, 0) << trial;
    EXPECT_NEAR(reached, expected, 0.006) << trial;
    EXPECT_LT((arm.q() - q).cwiseAbs().maxCoeff(), o.settle_tolerance);
    EXPECT_TRUE(arm.T_r_ee_nominal().isApprox(robot::forwardKinematics(model, arm.q())));
  }
}

// Any move, however short its requested duration: reached at the velocity limits plus the
// settling of a saturated start (bounded by v/a per joint and the lag), within 1.5 s.
TEST_F(SimArmTest, AggressiveSetPointsAreStillReached) {
  std::mt19937 rng(6);
  SimArm arm(model, cell.armA().q_home, SimArmOptions{}, 1);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::VectorXd q = randomConfig(rng, 0.05);
    double T = 0;
    for (int i = 0; i < q.size(); ++i)
      T = std::max(T, std::abs(q[i] - arm.reference()[i]) / lim.velocity[i]);
    arm.setTarget(q, 0.0);
    double t = 0;
    while (arm.moving() && t < T + 5) arm.step(0.001), t += 0.001;
    EXPECT_LT(t, T + 1.5) << trial;
    EXPECT_LT((arm.q() - q).cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST_F(SimArmTest, RampIsFollowedWithTheSecondOrderLag) {
  SimArmOptions o;
  o.bandwidth = 25;
  SimArm arm(model, cell.armA().q_home, o, 1);
  Eigen::VectorXd q = cell.armA().q_home;
  q[0] += 0.5;  // 0.5 rad in 2.5 s: 0.2 rad/s, below every limit
  arm.setTarget(q, 2.5);
  for (int k = 0; k < 2000; ++k) arm.step(0.001);
  const double lag_angle = arm.reference()[0] - arm.q()[0];
  EXPECT_NEAR(lag_angle / 0.2, 2.0 / o.bandwidth, 0.002);  // s
}

TEST_F(SimArmTest, LimitsAreNeverExceeded) {
  std::mt19937 rng(9);
  SimArm arm(model, cell.armA().q_home, SimArmOptions{}, 2);
  const double dt = 0.001;
  Eigen::VectorXd prev_dq = arm.dq();
  double worst_acc = 0, worst_vel = 0, worst_pos = 0;
  for (int move = 0; move < 30; ++move) {
    // Targets at and next to the limits, with durations too short to be feasible.
    Eigen::VectorXd q = randomConfig(rng);
    for (int i = 0; i < q.size(); ++i)
      if (move % 3 == 0) q[i] = (i + move) % 2 ? lim.upper[i] : lim.lower[i];
    arm.setTarget(q, move % 2 ? 0.0 : 0.05);
    for (int k = 0; k < 800; ++k) {
      arm.step(dt);
      for (int i = 0; i < q.size(); ++i) {
        worst_pos = std::max({worst_pos, arm.q()[i] - lim.upper[i], lim.lower[i] - arm.q()[i]});
        worst_vel = std::max(worst_vel, std::abs(arm.dq()[i]) - lim.velocity[i]);
        worst_acc = std::max(worst_acc, std::abs(arm.dq()[i] - prev_dq[i]) / dt - lim.acceleration[i]);
      }
      prev_dq = arm.dq();
    }
  }
  EXPECT_LE(worst_pos, 0.0);
  EXPECT_LE(worst_vel, 0.0);
  // Clamping at a position limit stops the joint: the only velocity change beyond the
  // acceleration limit allowed is that stop, so check accelerations away from the limits.
  EXPECT_LE(worst_acc, 1e-9 + lim.velocity.maxCoeff() / dt);
}

TEST_F(SimArmTest, AccelerationLimitHoldsAwayFromThePositionLimits) {
  std::mt19937 rng(10);
  SimArm arm(model, cell.armA().q_home, SimArmOptions{}, 3);
  const double dt = 0.001;
  Eigen::VectorXd prev_dq = arm.dq();
  double worst = -1;
  for (int move = 0; move < 20; ++move) {
    arm.setTarget(randomConfig(rng, 0.3), 0.0);
    for (int k = 0; k < 600; ++k) {
      arm.step(dt);
      for (int i = 0; i < model.dof(); ++i)
        worst = std::max(worst, std::abs(arm.dq()[i] - prev_dq[i]) / dt - lim.acceleration[i]);
      prev_dq = arm.dq();
    }
  }
  EXPECT_LE(worst, 1e-6);
}

TEST_F(SimArmTest, RepeatabilityMatchesTheModel) {
  for (double rep : {0.0001, 0.0003}) {
    SimArmOptions o;
    o.repeatability = rep;
    o.correlation_time = 0.5;
    SimArm arm(model, cell.armA().q_home, o, 7);
    Eigen::VectorXd qa = cell.armA().q_home, qb = qa;
    qb[0] += 0.3;
    qb[3] += 0.2;
    double sum2 = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const int n = 400;
    for (int k = 0; k < n; ++k) {
      arm.setTarget(k % 2 ? qa : qb, 0.6);
      while (arm.moving()) arm.step(0.001);
      const Eigen::Vector3d held = arm.repeatabilityOffset();
      // The deviation is the flange's true position minus the nominal FK of the encoders.
      const Eigen::Vector3d d = arm.T_r_ee_true().translation() - arm.T_r_ee_nominal().translation();
      EXPECT_LT((d - held).norm(), 1e-15);
      for (int s = 0; s < 100; ++s) arm.step(0.001);  // standing still: unchanged
      EXPECT_EQ(arm.repeatabilityOffset(), held);
      sum2 += d.squaredNorm();
      sum += d;
    }
    const double rms = std::sqrt(sum2 / n);
    // ~0.8 s of motion per move over tau = 0.5 s: nearly independent samples; 3-D RMS of
    // 400 samples is within ~4 % (1 sigma).
    EXPECT_NEAR(rms / rep, 1.0, 0.15) << rep;
    EXPECT_LT((sum / n).norm(), 0.25 * rep);
  }
}

}  // namespace
}  // namespace stentsew::sim
