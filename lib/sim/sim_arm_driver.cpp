#include "sim/sim_arm_driver.hpp"

#include <cstdio>

#include "robot/ik.hpp"
#include "robot/kinematics.hpp"

namespace stentsew::sim {
namespace {

template <typename... Args>
std::string format(const char* pattern, Args... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

}  // namespace


SimArmDriver::SimArmDriver(std::shared_ptr<SimWorld> world, int index)
    : world_(std::move(world)), index_(index), name_(std::string(1, char('A' + index))),
      device_("arm " + name_) {}

const robot::RobotModel& SimArmDriver::model() const { return world_->arm(index_).model(); }

bool SimArmDriver::unresponsive(cell::Status& status) {
  if (!world_->faults().arm_unresponsive[index_].active(world_->time())) return false;
  world_->advanceTo(world_->time() + world_->options().driver_timeout);
  status = cell::Status::failure(cell::FaultKind::Timeout, device_,
                                 "no answer from the controller");
  return true;
}

bool SimArmDriver::refuse(cell::Status& status) {
  int& n = world_->faults().arm_refuse_commands[index_];
  if (n <= 0) return false;
  --n;
  status = cell::Status::failure(cell::FaultKind::Refused, device_, "command rejected (injected)");
  return true;
}

cell::Status SimArmDriver::state(cell::ArmState& out) {
  cell::Status s;
  if (unresponsive(s)) return s;
  const SimArm& a = world_->arm(index_);
  out.t = world_->time();
  out.q = a.q();
  out.dq = a.dq();
  out.T_r_ee = a.T_r_ee_nominal();
  out.moving = a.moving();
  return s;
}

cell::Status SimArmDriver::commandJoints(const Eigen::VectorXd& q, double duration) {
  cell::Status s;
  if (unresponsive(s) || refuse(s)) return s;
  const robot::RobotModel& m = model();
  if (q.size() != m.dof())
    return cell::Status::failure(cell::FaultKind::Refused, device_,
                                 format("expected %d joint values, got %d", m.dof(), static_cast<int>(q.size())));
  if (!q.allFinite() || !std::isfinite(duration) || duration < 0)
    return cell::Status::failure(cell::FaultKind::Refused, device_, "non-finite set-point or duration");
  if (!robot::withinLimits(m, q, 1e-9)) {
    const Eigen::VectorXd margin = robot::jointLimitMargins(m, q);
    int j = 0;
    margin.minCoeff(&j);
    return cell::Status::failure(cell::FaultKind::Refused, device_,
                                 format("joint %d outside its limits (%.4f rad)", j + 1, q[j]));
  }
  world_->arm(index_).setTarget(q, duration);
  return s;
}

cell::Status SimArmDriver::commandPose(const geom::Pose& T_r_ee, double duration) {
  cell::Status s;
  if (unresponsive(s) || refuse(s)) return s;
  if (!geom::isFinite(T_r_ee) || !std::isfinite(duration) || duration < 0)
    return cell::Status::failure(cell::FaultKind::Refused, device_, "non-finite pose or duration");
  robot::IkOptions options;
  options.max_starts = 4;
  options.weight_limits = 0.01;
  const robot::IkResult ik = robot::solveIk(model(), T_r_ee, world_->arm(index_).target(), options);
  if (!ik.ok())
    return cell::Status::failure(cell::FaultKind::Refused, device_,
                                 "pose unreachable: " + ik.message);
  world_->arm(index_).setTarget(ik.q, duration);
  return s;
}

}  // namespace stentsew::sim
