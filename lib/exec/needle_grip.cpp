#include "exec/needle_grip.hpp"

#include <algorithm>
#include <cmath>

namespace stentsew::exec {

geom::Pose arcFlip(const vision::NeedleModel& needle) {
  const Eigen::Vector3d axis(std::cos(needle.arc / 2), std::sin(needle.arc / 2), 0);
  geom::Pose F = geom::Pose::Identity();
  F.linear() = Eigen::AngleAxisd(M_PI, axis).toRotationMatrix();
  return F;
}

namespace {

// z_n along +x_d (the nominal grip's orientation), else the flipped description.
bool flips(const geom::Pose& T_d_n) { return T_d_n.linear().col(2).x() < 0; }

}  // namespace

GripSearch gripSearchAt(const vision::NeedleModel& needle, const geom::Pose& T_d_n_expected, double grip_angle) {
  GripSearch s;
  s.model = needle;
  s.model.grip_angle = std::clamp(grip_angle, 0.0, needle.arc);
  s.flipped = flips(T_d_n_expected);
  s.expected = vision::needleOffset(s.model, s.flipped ? geom::Pose(T_d_n_expected * arcFlip(needle)) : T_d_n_expected);
  return s;
}

GripSearch gripSearch(const vision::NeedleModel& needle, const geom::Pose& T_d_n_expected) {
  const geom::Pose T = flips(T_d_n_expected) ? geom::Pose(T_d_n_expected * arcFlip(needle)) : T_d_n_expected;
  // The grip angle whose offset form reproduces T best (exactly for a pose of that form):
  // a grid over the arc, then golden-section refinement around the best node.
  const auto residual = [&](double g) {
    vision::NeedleModel m = needle;
    m.grip_angle = g;
    const geom::PoseError e = geom::poseError(vision::T_d_n(m, vision::needleOffset(m, T)), T);
    return e.translation + needle.radius * e.rotation;
  };
  const int n = 180;
  double best = 0, best_r = INFINITY;
  for (int k = 0; k <= n; ++k) {
    const double g = needle.arc * k / n, r = residual(g);
    if (r < best_r) best_r = r, best = g;
  }
  double lo = std::max(0.0, best - needle.arc / n), hi = std::min(needle.arc, best + needle.arc / n);
  const double phi = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 60; ++it) {
    const double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
    if (residual(a) < residual(b))
      hi = b;
    else
      lo = a;
  }
  return gripSearchAt(needle, T_d_n_expected, 0.5 * (lo + hi));
}

geom::Pose gripFromDetection(const GripSearch& search, const geom::Pose& T_d_n_found) {
  return search.flipped ? geom::Pose(T_d_n_found * arcFlip(search.model)) : T_d_n_found;
}

geom::Pose closedGrip(const vision::NeedleModel& needle, const vision::JawModel& jaws, const geom::Pose& T_d_n,
                      bool held_elsewhere) {
  if (held_elsewhere) return T_d_n;
  const std::optional<vision::JawClosure> c = vision::closeJaws(needle, jaws, T_d_n);
  return c ? c->T_d_n_seated : T_d_n;
}

}  // namespace stentsew::exec
