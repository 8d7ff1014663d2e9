#pragma once
// Task-context speed ratio R (the paper's Section III-B, "Trajectory Optimisation for Task
// Contexts"): where the demonstrations agree (small spread: contact-driven, e.g. piercing)
// the robot is slowed down, where they vary widely (end-point driven) it is sped up.
// R multiplies the duration: a step of the reference trajectory lasting dt is reproduced
// in R * dt, so R = 2 is twice as slow and R = 0.5 twice as fast.
//
// The paper calls its inputs "the variance of the translation in meters and the rotation in
// degrees"; a variance of 0.01 m^2 (a 10 cm spread) would make every part of a stitch
// "contact", so the inputs are read as spreads in the units named: the RMS deviation of the
// demonstrations from their mean at one time step, i.e. the standard deviation, in m for
// the position (sqrt of the trace of the 3 x 3 position covariance: the RMS distance) and
// in degrees for the orientation (sqrt of the trace of the rotation-vector covariance).
//
// The paper's three cases overlap ("or" in each). They are taken in the paper's order,
// the first that holds wins, which gives a partition:
//   R = fast   (0.5) if t > translation_high or r > rotation_high_deg
//   R = medium (1.5) else if t >= translation_low or r >= rotation_low_deg
//   R = slow   (2.0) otherwise (t < translation_low and r < rotation_low_deg).
#include <Eigen/Core>

namespace stentsew::learn {

struct SpeedRatioOptions {
  double translation_high = 0.01, translation_low = 0.005;  // m
  double rotation_high_deg = 15, rotation_low_deg = 5;      // deg
  double slow = 2.0, medium = 1.5, fast = 0.5;              // duration multipliers R
};

// Preconditions (std::invalid_argument): spreads finite and >= 0; thresholds finite with
// 0 <= low <= high; ratios finite and > 0.
double speedRatio(double translation_spread, double rotation_spread_deg,
                  const SpeedRatioOptions& options = {});

struct PoseSpread {
  double translation = 0;   // m, RMS distance from the mean position
  double rotation_deg = 0;  // deg, RMS rotation angle from the mean orientation
};

// From a 6 x 6 (or larger, leading block used) covariance of [x, y, z, rx, ry, rz] in m and
// rad, e.g. a GMR covariance or the covariance across demonstrations at one time step:
// sqrt(trace) of the position block and of the rotation-vector block (converted to deg).
PoseSpread poseSpread(const Eigen::MatrixXd& pose_covariance);

}  // namespace stentsew::learn
