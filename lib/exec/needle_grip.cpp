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

GripSearch gripSearch(const vision::NeedleModel& needle, const geom::Pose& T_d_n_expected) {
  GripSearch s;
  s.model = needle;
  geom::Pose T = T_d_n_expected;
  // z_n along +x_d (the nominal grip's orientation), else the flipped description.
  if (T.linear().col(2).x() < 0) {
    T = T * arcFlip(needle);
    s.flipped = true;
  }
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
  s.model.grip_angle = 0.5 * (lo + hi);
  s.expected = vision::needleOffset(s.model, T);
  return s;
}

geom::Pose gripFromDetection(const GripSearch& search, const geom::Pose& T_d_n_found) {
  return search.flipped ? geom::Pose(T_d_n_found * arcFlip(search.model)) : T_d_n_found;
}

}  // namespace stentsew::exec
