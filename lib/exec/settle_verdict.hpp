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
//  - ByFusion: E is established and the fused median is within tolerance (soft_factor x it
//    when carrying on is allowed). Fused: each view blended with the tool where the run's
//    rigid hand-eye fit and the joints put it, by the weight the arm is commanded with
//    (HandEyeCorrection::commandE). A driver commanded through that blend ends where the
//    blend puts its target, so the views alone judge it by another estimate than the one it
//    was moved with: at P1's end (D, seed 107, slot 9) A was seen 1.07 mm and 0.55 deg off
//    in a pose whose views were 0.5-1 mm off in depth, the true tool 0.1 mm from its target.
//    For robot C (the delivery) each view is fused as the slot estimate fuses it, with C's
//    encoders (SlotEstimate::mandrel): the stitch is sewn in the slot measured that way;
//  - NotConverged otherwise.
// Units: m, rad.
#include "geom/pose.hpp"

namespace stentsew::exec {

enum class SettleVerdict { Waiting, Converged, CarriedOn, ByKinematics, ByFusion, NotConverged };

struct SettleState {
  geom::PoseError seen{INFINITY, INFINITY};       // median of the last settle_frames views
  geom::PoseError kinematic{INFINITY, INFINITY};  // E * FK(q) against the target
  geom::PoseError fused{INFINITY, INFINITY};      // median of the fused views (none: infinite)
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
