#pragma once
// A solid cylinder with flat ends: the points within `radius` of the line through a and b,
// between the planes through a and b normal to it (precondition: a != b). Units and frame
// are the caller's (metres in stentsew).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace stentsew::geom {

struct Cylinder {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::UnitZ();
  double radius = 0;

  // The nearest point of the axis segment to x.
  Eigen::Vector3d closestOnAxis(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d ab = b - a;
    return a + std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) * ab;
  }
  // Signed distance of x from the surface (negative inside; exact, with the rim's edges).
  double distance(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d ab = b - a;
    const double length = ab.norm();
    const Eigen::Vector3d u = ab / length;
    const double t = (x - a).dot(u);
    const double d_radial = (x - a - t * u).norm() - radius;
    const double d_axial = std::abs(t - length / 2) - length / 2;
    return std::min(std::max(d_radial, d_axial), 0.0) +
           std::hypot(std::max(d_radial, 0.0), std::max(d_axial, 0.0));
  }
};

}  // namespace stentsew::geom
