#pragma once
// The physics of one simulated arm (ground truth; the executor sees it only through
// SimArmDriver). Frames: the arm's base r (its true pose in the world is the world's
// business), flange ee. Units: rad, rad/s, rad/s^2, m, s.
//
// Controller: a set-point (q*, T) starts a reference r(t) that moves linearly from the
// current reference to q* in max(T, the time the velocity limits need), so streamed
// set-points give a continuous reference. The motor angles q (what the encoders read)
// follow it as a critically damped second-order system without velocity feed-forward,
//   qdd = w^2 (r - q) - 2 w qd,
// with |qdd_i| <= acceleration_i, |qd_i| <= velocity_i and q_i held inside [lower_i,
// upper_i] (the limits are never exceeded): a ramp is followed with a lag of 2 / w s, a
// step settles to 1e-4 of its size in ~ 11.2 / w s. Semi-implicit Euler at the world's
// step.
//
// Repeatability: the flange is displaced from FK(q) by a position offset delta (in r)
// that the encoders do not see, T_r_ee_true = Trans(delta) * FK(q): a Gauss-Markov
// process with per-axis standard deviation repeatability / sqrt(3) (so E|delta|^2 =
// repeatability^2) that evolves only while the arm moves, with correlation time tau of
// motion. Deterministic for a given seed.
#include <Eigen/Core>
#include <random>

#include "geom/pose.hpp"
#include "robot/robot_model.hpp"

namespace stentsew::sim {

struct SimArmOptions {
  double bandwidth = 30.0;               // rad/s, w
  double default_acceleration = 10.0;    // rad/s^2 where the model sets none
  double settle_tolerance = 1e-4;        // rad: within this of q* and still = reached
  double repeatability = 0.0;            // m RMS
  double correlation_time = 0.5;         // s of motion
};

class SimArm {
 public:
  // Preconditions (std::invalid_argument): q0 of model.dof() entries inside the limits.
  SimArm(robot::RobotModel model, const Eigen::VectorXd& q0, const SimArmOptions& options,
         std::uint64_t seed);

  // q* must be inside the limits (checked by the driver); duration >= 0.
  void setTarget(const Eigen::VectorXd& q_target, double duration);
  // Holds the current reference (an arm that stops answering keeps its last set-point).
  void step(double dt);

  const robot::RobotModel& model() const { return model_; }
  const Eigen::VectorXd& q() const { return q_; }    // motor = encoder angles
  const Eigen::VectorXd& dq() const { return dq_; }
  const Eigen::VectorXd& target() const { return target_; }
  const Eigen::VectorXd& reference() const { return ref_; }
  bool moving() const;
  const Eigen::Vector3d& repeatabilityOffset() const { return delta_; }  // m, in r
  // FK of the encoder angles (what the controller reports) and the true flange pose.
  const geom::Pose& T_r_ee_nominal() const { return T_nominal_; }
  geom::Pose T_r_ee_true() const;

 private:
  robot::RobotModel model_;
  robot::JointLimits limits_;
  SimArmOptions options_;
  Eigen::VectorXd q_, dq_, ref_, ref_rate_, target_;
  double ref_remaining_ = 0;  // s until the reference reaches the target
  Eigen::Vector3d delta_ = Eigen::Vector3d::Zero();
  geom::Pose T_nominal_;
  std::mt19937_64 rng_;
};

}  // namespace stentsew::sim
