#pragma once
// Searching for the needle around an expected grip that is not the model's nominal one.
//
// The detector (vision/needle_detector.hpp) searches offsets T_d_n = offsetPose(o) *
// T_d_n_nominal(grip_angle) around the nominal grip of its NeedleModel. Driver B holds the
// needle near its tip from the other side, and any driver may hold it at another point of
// the arc, so the expected grip T_d_n_exp is first written in that form: with
//   F = rotation by pi about the arc's bisector (cos(arc/2), sin(arc/2), 0) in n,
// which maps p(phi) to p(arc - phi) (the same point set, tip and swage swapped), either
// T_d_n_exp or T_d_n_exp * F has its z axis along +x_d; the grip angle g of a model M_g is
// the one whose offset form T_d_n(M_g, needleOffset(M_g, .)) reproduces that pose best
// (exactly when it is of that form), and o = needleOffset(M_g, .) the expected offset.
// A detection with M_g found at T' means the needle is at T' (unflipped) or T' * F.
// Frames: d the jaw frame, n the needle frame (vision/needle_model.hpp). Units: m, rad.
#include "geom/pose.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::exec {

struct GripSearch {
  vision::NeedleModel model;     // the needle with grip_angle set for this grip
  bool flipped = false;          // the search's pose is T_d_n * F
  vision::NeedleOffset expected; // the expected grip's offset in `model`
};

geom::Pose arcFlip(const vision::NeedleModel& needle);  // F (an involution)
GripSearch gripSearch(const vision::NeedleModel& needle, const geom::Pose& T_d_n_expected);
// The same description with the grip angle given (clamped to [0, arc]) instead of fitted.
GripSearch gripSearchAt(const vision::NeedleModel& needle, const geom::Pose& T_d_n_expected, double grip_angle);
// The needle's pose from a detection made with `search.model`.
geom::Pose gripFromDetection(const GripSearch& search, const geom::Pose& T_d_n_found);

// The grip of jaws that closed on a needle lying at T_d_n in their frame (as the executor
// believes it). `held_elsewhere`: the other driver clamps it or it passes through the
// fabric, so the closing jaws cannot drag it: gripped as it lies (T_d_n). Otherwise it
// seats (vision::closeJaws: the wire's point nearest the jaws' axis centred between the
// faces, laid across them); as it lies when no wire is within the jaws. The cell's needle
// seats later, once these jaws alone hold it clear of the fabric: call again then with
// held_elsewhere = false. (The grip's random slip is the detector's to find.)
geom::Pose closedGrip(const vision::NeedleModel& needle, const vision::JawModel& jaws, const geom::Pose& T_d_n,
                      bool held_elsewhere);

}  // namespace stentsew::exec
