#pragma once
// Whether a tool held at its target has settled there (the executor's settle at a
// primitive's end, an approach, a delivery), from what the camera and the arm report.
//
// Converged: the median over the last settle_frames views is within tolerance. When the
// settle time is up:
//  - CarriedOn: that median is within soft_factor x the tolerance (a small miss at a
//    primitive's end, the needle possibly in the fabric, is carried on with);
//  - ByKinematics: the correction E is established (>= min_samples views) and left out the
//    last settle_frames views as outliers (its gate: an adaptor seen grazing or partly
//    hidden), and the tool where E and the arm's joints put it is within tolerance: E is
//    the mean of many earlier views, and the views that disagree are the ones E rejects;
//  - NotConverged otherwise.
// Units: m, rad.
#include "geom/pose.hpp"

namespace stentsew::exec {

enum class SettleVerdict { Waiting, Converged, CarriedOn, ByKinematics, NotConverged };

struct SettleState {
  geom::PoseError seen{INFINITY, INFINITY};       // median of the last settle_frames views
  geom::PoseError kinematic{INFINITY, INFINITY};  // E * FK(q) against the target
  int correction_samples = 0;
  int rejected_in_a_row = 0;                      // views E's gate left out, the last ones
  bool timed_out = false;
};

struct SettleTolerance {
  double position = 0;     // m
  double rotation = 0;     // rad
  double soft_factor = 0;  // 0: no carrying on
  int min_samples = 0;     // E established
  int settle_frames = 5;
};

SettleVerdict settleVerdict(const SettleState& s, const SettleTolerance& tol);

}  // namespace stentsew::exec
