#pragma once
// A robot arm as the executor sees it: measured joint state, streaming joint or Cartesian
// set-points at the control rate, and its kinematic model and limits. Frames: poses are of
// the flange (ee) in the arm's own base frame r as the arm's controller computes them from
// its encoders; where that base sits in the camera frame is not known exactly (hand-eye
// calibration error), which is why the executor servos on what the camera sees.
// Units: rad, rad/s, m, s.
#include <Eigen/Core>

#include "cell/fault.hpp"
#include "geom/pose.hpp"
#include "robot/robot_model.hpp"

namespace stentsew::cell {

struct ArmState {
  double t = 0;                  // s, when the state was measured
  Eigen::VectorXd q, dq;         // rad, rad/s (measured)
  geom::Pose T_r_ee;             // the controller's forward kinematics of q
  bool moving = false;           // the set-point is not yet reached
};

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  virtual const std::string& name() const = 0;          // "A", "B", "C"
  virtual const robot::RobotModel& model() const = 0;   // kinematics and limits
  virtual Status state(ArmState& out) = 0;
  // Joint set-point to be reached within `duration` s (>= one control period); the
  // controller interpolates and respects velocity and acceleration limits. Refused (not
  // clamped) when q is outside the joint limits.
  virtual Status commandJoints(const Eigen::VectorXd& q, double duration) = 0;
  // Cartesian set-point of the flange in r, solved by the controller's own IK near the
  // current configuration; Refused when unreachable.
  virtual Status commandPose(const geom::Pose& T_r_ee, double duration) = 0;
};

}  // namespace stentsew::cell
