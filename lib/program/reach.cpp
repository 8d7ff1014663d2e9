#include "program/reach.hpp"

#include <fmt/core.h>

#include <stdexcept>

#include "robot/kinematics.hpp"

namespace stentsew::program {

namespace {

// Tracks the path from a solved first step.
ReachResult track(const robot::RobotModel& model, const std::vector<geom::Pose>& poses, const std::vector<double>& t,
                  const Eigen::VectorXd& q0, const ReachOptions& options) {
  ReachResult r;
  const robot::JointLimits L = model.limits();
  Eigen::VectorXd q_prev = q0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    robot::IkResult s;
    if (k == 0) {
      s.status = robot::IkResult::Status::Converged;
      s.q = q0;
    } else {
      robot::IkOptions ik = options.ik;
      ik.limit_margin = options.joint_margin;
      ik.max_starts = options.max_starts_tracking;
      ik.weight_previous = options.tracking_weight;
      s = robot::solveIk(model, poses[k], q_prev, ik);
    }
    if (!s.ok()) {
      r.status = ReachResult::Status::Unreachable;
      r.failed_step = k;
      const Eigen::VectorXd m = robot::jointLimitMargins(model, s.q);
      Eigen::Index j = 0;
      m.minCoeff(&j);
      r.message = fmt::format("no joint configuration within the limits less {:.1f} deg follows the path here "
                              "(closest: {:.2f} mm, {:.2f} deg off, joint {} {:.1f} deg from its limit)",
                              options.joint_margin * 180 / M_PI, 1e3 * s.position_error,
                              s.rotation_error * 180 / M_PI, model.joints[j].name, m[j] * 180 / M_PI);
      return r;
    }
    if (!t.empty() && k > 0) {
      const double dt = t[k] - t[k - 1];
      for (int j = 0; j < model.dof(); ++j) {
        const double v = std::abs(s.q[j] - q_prev[j]) / dt;
        if (v > L.velocity[j]) {
          r.status = ReachResult::Status::TooFast;
          r.failed_step = k;
          r.message = fmt::format("joint {} would move at {:.2f} rad/s, over its limit {:.2f} rad/s "
                                  "({:.1f} deg in {:.3f} s: the arm changes configuration or the "
                                  "reference is too fast)", model.joints[j].name, v, L.velocity[j],
                                  std::abs(s.q[j] - q_prev[j]) * 180 / M_PI, dt);
          return r;
        }
      }
    }
    const Eigen::VectorXd m = robot::jointLimitMargins(model, s.q);
    Eigen::Index j = 0;
    const double least = m.minCoeff(&j);
    if (least < r.min_margin) {
      r.min_margin = least;
      r.min_margin_step = k;
      r.min_margin_joint = static_cast<int>(j);
    }
    r.q.push_back(s.q);
    q_prev = s.q;
  }
  return r;
}

}  // namespace

ReachResult checkReach(const robot::RobotModel& model, const std::vector<geom::Pose>& poses,
                       const std::vector<double>& t, const Eigen::VectorXd& q_seed,
                       const ReachOptions& options) {
  if (q_seed.size() != model.dof()) throw std::invalid_argument("checkReach: seed of the wrong size");
  if (poses.empty()) throw std::invalid_argument("checkReach: no poses");
  if (!t.empty() && t.size() != poses.size()) throw std::invalid_argument("checkReach: one time per pose");
  std::vector<Eigen::VectorXd> seeds{q_seed};
  const int last = model.dof() - 1;
  const double lo = model.joints[last].lower + options.joint_margin, hi = model.joints[last].upper - options.joint_margin;
  for (int i = 0; i < options.start_candidates && hi > lo; ++i) {
    Eigen::VectorXd s = q_seed;
    s[last] = lo + (hi - lo) * (i + 0.5) / options.start_candidates;
    seeds.push_back(s);
  }
  std::vector<Eigen::VectorXd> starts;
  robot::IkResult closest;
  for (const auto& seed : seeds) {
    robot::IkOptions ik = options.ik;
    ik.limit_margin = options.joint_margin;
    ik.max_starts = options.max_starts_first;
    const robot::IkResult s = robot::solveIk(model, poses.front(), seed, ik);
    if (!s.ok()) {
      if (closest.q.size() == 0 || s.position_error < closest.position_error) closest = s;
      continue;
    }
    bool distinct = true;
    for (const auto& q : starts) distinct &= (q - s.q).cwiseAbs().maxCoeff() > 1e-3;
    if (distinct) starts.push_back(s.q);
  }
  ReachResult best;
  if (starts.empty()) {
    best.status = ReachResult::Status::Unreachable;
    const Eigen::VectorXd m = robot::jointLimitMargins(model, closest.q);
    Eigen::Index j = 0;
    m.minCoeff(&j);
    best.message = fmt::format("no joint configuration within the limits less {:.1f} deg reaches the pose "
                               "(closest: {:.2f} mm, {:.2f} deg off, joint {} {:.1f} deg from its limit)",
                               options.joint_margin * 180 / M_PI, 1e3 * closest.position_error,
                               closest.rotation_error * 180 / M_PI, model.joints[j].name, m[j] * 180 / M_PI);
    best.candidates_tried = static_cast<int>(seeds.size());
    return best;
  }
  bool have = false;
  for (const auto& q0 : starts) {
    ReachResult r = track(model, poses, t, q0, options);
    const bool better = !have || (r.ok() && (!best.ok() || r.min_margin > best.min_margin)) ||
                        (!r.ok() && !best.ok() && r.failed_step > best.failed_step);
    if (better) {
      best = std::move(r);
      have = true;
    }
  }
  best.candidates_tried = static_cast<int>(starts.size());
  return best;
}

}  // namespace stentsew::program
