#pragma once
// Whether an arm can follow a sequence of flange poses within its joint limits: IK at each
// step, warm-started from the previous step's solution (robot/ik.hpp), with the joint
// limits shrunk by a margin, and the joint velocity needed between consecutive steps
// checked against the arm's velocity limits. Frames: poses T_base_flange in the arm's
// base frame (m); q in rad; times in s.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "robot/ik.hpp"
#include "robot/robot_model.hpp"

namespace stentsew::program {

// The start matters for a redundant arm: a path that rolls the tool (the needle turning
// about the jaws) needs the last joint started where it has room. So the first step is
// solved from several seeds (q_seed, and q_seed with the last joint spread over its
// range), each distinct solution is tracked along the whole path, and the path that
// succeeds with the largest least margin wins; when none succeeds, the failure reported
// is the one that got furthest.
struct ReachOptions {
  double joint_margin = 5.0 * M_PI / 180.0;  // rad from every joint limit
  robot::IkOptions ik;           // limit_margin is set from joint_margin
  int start_candidates = 7;      // seeds of the last joint across its range (plus q_seed)
  int max_starts_first = 16;     // IK starts for the first step, per seed
  int max_starts_tracking = 4;   // for later steps (seeded from the previous step)
  double tracking_weight = 10.0; // IK weight of closeness to the previous step
};

struct ReachResult {
  enum class Status { Ok, Unreachable, TooFast };
  Status status = Status::Ok;
  std::size_t failed_step = 0;   // first failing step (Unreachable, TooFast)
  std::string message;           // why, with the values
  std::vector<Eigen::VectorXd> q;  // solution per step (up to the failure)
  double min_margin = INFINITY;  // rad, least distance to a limit over the steps solved
  std::size_t min_margin_step = 0;
  int min_margin_joint = -1;
  int candidates_tried = 0;
  bool ok() const { return status == Status::Ok; }
};

// `t` (one per pose, increasing) gives the time between steps for the velocity check;
// empty skips it. Precondition: q_seed.size() == model.dof(); t empty or poses.size();
// poses not empty.
ReachResult checkReach(const robot::RobotModel& model, const std::vector<geom::Pose>& T_base_flange,
                       const std::vector<double>& t, const Eigen::VectorXd& q_seed,
                       const ReachOptions& options = {});

}  // namespace stentsew::program
