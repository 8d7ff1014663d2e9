#include "sim/sim_arm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "robot/kinematics.hpp"

namespace stentsew::sim {

SimArm::SimArm(robot::RobotModel model, const Eigen::VectorXd& q0,
               const SimArmOptions& options, std::uint64_t seed)
    : model_(std::move(model)), limits_(model_.limits()), options_(options), rng_(seed) {
  if (q0.size() != model_.dof() || !robot::withinLimits(model_, q0))
    throw std::invalid_argument("SimArm: initial configuration outside the joint limits");
  for (int i = 0; i < limits_.size(); ++i)
    if (!std::isfinite(limits_.acceleration[i]) || limits_.acceleration[i] <= 0)
      limits_.acceleration[i] = options_.default_acceleration;
  q_ = ref_ = target_ = q0;
  dq_ = ref_rate_ = Eigen::VectorXd::Zero(q0.size());
  std::normal_distribution<double> normal(0.0, options_.repeatability / std::sqrt(3.0));
  for (int k = 0; k < 3; ++k) delta_[k] = normal(rng_);
  T_nominal_ = robot::forwardKinematics(model_, q_);
}

void SimArm::setTarget(const Eigen::VectorXd& q_target, double duration) {
  const Eigen::VectorXd d = q_target - ref_;
  double T = std::max(duration, 0.0);
  for (int i = 0; i < d.size(); ++i) T = std::max(T, std::abs(d[i]) / limits_.velocity[i]);
  target_ = q_target;
  if (T <= 0) {
    ref_ = target_;
    ref_rate_.setZero();
    ref_remaining_ = 0;
  } else {
    ref_rate_ = d / T;
    ref_remaining_ = T;
  }
}

void SimArm::step(double dt) {
  if (ref_remaining_ > dt) {
    ref_ += ref_rate_ * dt;
    ref_remaining_ -= dt;
  } else {
    ref_ = target_;
    ref_rate_.setZero();
    ref_remaining_ = 0;
  }
  const double w = options_.bandwidth;
  const bool was_moving = moving();
  for (int i = 0; i < q_.size(); ++i) {
    const double a = std::clamp(w * w * (ref_[i] - q_[i]) - 2 * w * dq_[i],
                                -limits_.acceleration[i], limits_.acceleration[i]);
    dq_[i] = std::clamp(dq_[i] + a * dt, -limits_.velocity[i], limits_.velocity[i]);
    q_[i] += dq_[i] * dt;
    if (q_[i] < limits_.lower[i]) q_[i] = limits_.lower[i], dq_[i] = std::max(dq_[i], 0.0);
    if (q_[i] > limits_.upper[i]) q_[i] = limits_.upper[i], dq_[i] = std::min(dq_[i], 0.0);
  }
  if (was_moving && options_.repeatability > 0) {
    // Exact discretisation of the Ornstein-Uhlenbeck process over dt of motion.
    const double tau = options_.correlation_time;
    const double decay = std::exp(-dt / tau);
    const double sigma = options_.repeatability / std::sqrt(3.0);
    std::normal_distribution<double> normal(0.0, sigma * std::sqrt(1 - decay * decay));
    for (int k = 0; k < 3; ++k) delta_[k] = decay * delta_[k] + normal(rng_);
  }
  T_nominal_ = robot::forwardKinematics(model_, q_);
}

bool SimArm::moving() const {
  if (ref_remaining_ > 0) return true;
  for (int i = 0; i < q_.size(); ++i)
    if (std::abs(target_[i] - q_[i]) > options_.settle_tolerance || std::abs(dq_[i]) > 1e-3)
      return true;
  return false;
}

geom::Pose SimArm::T_r_ee_true() const {
  geom::Pose T = T_nominal_;
  T.translation() += delta_;
  return T;
}

}  // namespace stentsew::sim
