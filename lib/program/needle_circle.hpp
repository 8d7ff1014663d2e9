#pragma once
// The needle's circle through the fabric: a curved needle in the fabric can only turn about
// its own axis (z_n through the circle's centre, the needle frame's origin); anything else
// cuts the fabric or moves the wire under the stent, which the stitch model scores as it is.
// Each demonstration turns the needle so (lib/demo/synthesiser.hpp), each about its own
// circle, but the GMR mean of five trials does not: on the shipped demonstrations the
// learned P1-P3 needle centre wanders by ~0.2 mm in height while the needle is in the
// fabric (3.29-3.47 mm above the slot with a 0.08 mm depth margin), and its highest point,
// in P2 and early in P3, is where the needle passes closest under the wire.
//
// constrainToNeedleCircle replaces the needle's pose wherever the needle is in, or about to
// enter or leave, the fabric by the pose on one circle: centre c and axis a fitted to the
// poses in the fabric (their mean), each pose's turn about a kept (x_n projected onto the
// plane normal to a) and made non-decreasing (the needle never backs out along its own
// path). The fabric is taken as the slot's x-y plane (z_s = 0); a pose's height is that of
// its lowest arc point. Below 0 the pose is on the circle; from 0 to blend_height above it,
// it is blended into the learned one (geom::interpolate, weight linear in the height).
//
// The three references are the needle's (P1 and P3, in s0) and driver B's (P2, in s0, the
// needle held at grip_B = inverse(T_s0_dB(P2 start)) * T_s0_n(P1 end), as the executor
// takes it); B's poses move with the needle it holds, so grip_B is unchanged. Frames: s0 the
// demonstration slot, n the needle (vision/needle_model.hpp), dB driver B's jaws. Units: m, rad.
#include <Eigen/Core>
#include <string>

#include "geom/pose.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::program {

struct NeedleCircleOptions {
  double blend_height = 1e-3;  // m above the fabric over which the learned pose returns
  int arc_samples = 33;        // points along the arc for its lowest point
};

struct NeedleCircleResult {
  enum class Status { Constrained, NeverInFabric };
  Status status = Status::NeverInFabric;
  std::string message;
  Eigen::Vector3d centre_s0 = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d axis_s0 = Eigen::Vector3d::UnitZ();   // unit
  int poses_in_fabric = 0;  // over P1, P2 (through grip_B) and P3
  int poses_changed = 0;
  double max_shift = 0;     // m, the largest move of a needle centre
  double max_turn = 0;      // rad, the largest change of a needle orientation
  bool constrained() const { return status == Status::Constrained; }
};

// The lowest point of the needle's arc at T_s0_n, as a height above z_s0 = 0 (m).
double lowestArcHeight(const vision::NeedleModel& needle, const geom::Pose& T_s0_n, int samples);

// Preconditions (std::invalid_argument): p1 and p3 non-empty needle poses, p2_dB non-empty;
// options.blend_height > 0, options.arc_samples >= 2. Modifies the three in place.
NeedleCircleResult constrainToNeedleCircle(const vision::NeedleModel& needle, std::vector<geom::Pose>& p1_s0_n,
                                           std::vector<geom::Pose>& p2_s0_dB, std::vector<geom::Pose>& p3_s0_n,
                                           const NeedleCircleOptions& options = {});

}  // namespace stentsew::program
