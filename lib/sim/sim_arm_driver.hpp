#pragma once
// cell::ArmDriver of a simulated arm: what an arm controller would report and accept.
// state(): the encoder angles and rates, the NOMINAL model's forward kinematics of them in
// the arm's base frame r (the controller knows neither its true base in the world nor its
// repeatability deviation), `moving` until the set-point is reached. commandJoints(): a
// set-point inside the joint limits (tolerance 1e-9 rad) of the model's size, a finite
// duration >= 0; otherwise Refused. commandPose(): IK (robot/ik.hpp) near the last
// set-point; Refused when it does not converge within the limits. Faults from
// SimWorld::faults(): while the arm is unresponsive every call blocks for driver_timeout
// (the world advances) and returns Timeout; refuse_commands refuses the next commands.
#include <memory>

#include "cell/arm_driver.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

class SimArmDriver : public cell::ArmDriver {
 public:
  SimArmDriver(std::shared_ptr<SimWorld> world, int index);
  const std::string& name() const override { return name_; }
  const robot::RobotModel& model() const override;
  cell::Status state(cell::ArmState& out) override;
  cell::Status commandJoints(const Eigen::VectorXd& q, double duration) override;
  cell::Status commandPose(const geom::Pose& T_r_ee, double duration) override;

 private:
  bool unresponsive(cell::Status& status);
  bool refuse(cell::Status& status);
  std::shared_ptr<SimWorld> world_;
  int index_;
  std::string name_, device_;
};

}  // namespace stentsew::sim
