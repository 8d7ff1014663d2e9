#include "vision/needle_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stentsew::vision {

Eigen::Vector3d NeedleModel::point(double phi) const {
  return radius * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0);
}

Eigen::Vector3d NeedleModel::tangent(double phi) const {
  return Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0);
}

std::vector<Eigen::Vector3d> NeedleModel::arcPoints(int count) const {
  if (count < 2) throw std::invalid_argument("NeedleModel::arcPoints: count < 2");
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(count);
  for (int i = 0; i < count; ++i) pts.push_back(point(arc * i / (count - 1)));
  return pts;
}

geom::Pose NeedleModel::T_d_n_nominal() const {
  const Eigen::Vector3d x_d = Eigen::Vector3d::UnitX(), y_d = Eigen::Vector3d::UnitY(),
                        z_d = Eigen::Vector3d::UnitZ();
  const double g = grip_angle;
  Eigen::Matrix3d R;
  R.col(0) = std::cos(g) * y_d - std::sin(g) * z_d;
  R.col(1) = std::sin(g) * y_d + std::cos(g) * z_d;
  R.col(2) = x_d;
  return geom::makePose(R, -radius * y_d);
}

geom::Pose offsetPose(const NeedleOffset& o) {
  geom::Pose T = geom::Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(o.rx, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(o.ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(o.rz, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(o.tx, 0, 0);
  return T;
}

geom::Pose T_d_n(const NeedleModel& needle, const NeedleOffset& o) {
  return offsetPose(o) * needle.T_d_n_nominal();
}

NeedleOffset needleOffset(const NeedleModel& needle, const geom::Pose& T_d_n) {
  const geom::Pose O = T_d_n * needle.T_d_n_nominal().inverse();
  // O.linear() = Rx(a) Ry(b) Rz(c): Eigen's eulerAngles(0, 1, 2) gives a, b, c with
  // b in [-pi/2, pi/2] once a is folded into [-pi/2, pi/2] (the search range is inside).
  const Eigen::Matrix3d& R = O.linear();
  NeedleOffset o;
  o.ry = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  o.rx = std::atan2(-R(1, 2), R(2, 2));
  o.rz = std::atan2(-R(0, 1), R(0, 0));
  o.tx = O.translation().x();
  return o;
}

std::optional<JawClosure> closeJaws(const NeedleModel& needle, const JawModel& jaws, const geom::Pose& T_d_n,
                                    int samples) {
  const double x_lo = -jaws.jaw_length + jaws.tip_overhang, x_hi = jaws.tip_overhang;
  const double dphi = needle.arc / (samples - 1.0);
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < samples; ++k) {
    const Eigen::Vector3d p = T_d_n * needle.point(k * dphi);
    if (p.x() < x_lo || p.x() > x_hi) continue;
    const double d = std::hypot(p.y(), p.z());
    if (d < best_d) best_d = d, best = k;
  }
  if (best < 0) return std::nullopt;
  const auto axisDistance = [&](double phi) {
    const Eigen::Vector3d q = T_d_n * needle.point(phi);
    return std::hypot(q.y(), q.z());
  };
  double lo = std::max(0.0, (best - 1) * dphi), hi = std::min(needle.arc, (best + 1) * dphi);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 60; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (axisDistance(a) < axisDistance(b)) hi = b; else lo = a;
  }
  JawClosure c;
  c.phi = (lo + hi) / 2;
  c.p_d = T_d_n * needle.point(c.phi);
  if (c.p_d.x() < x_lo || c.p_d.x() > x_hi) return std::nullopt;
  const Eigen::Vector3d t = T_d_n.linear() * needle.tangent(c.phi);
  const Eigen::Vector3d t_flat = t - t.dot(Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitY();
  geom::Pose centre = geom::Pose::Identity();
  if (t_flat.norm() > 1e-6) centre.linear() = Eigen::Quaterniond::FromTwoVectors(t, t_flat.normalized()).toRotationMatrix();
  centre.translation() = Eigen::Vector3d(c.p_d.x(), 0, c.p_d.z()) - centre.linear() * c.p_d;  // p -> (x, 0, z)
  c.T_d_n_seated = centre * T_d_n;
  return c;
}

GripDeviation gripDeviation(const geom::Pose& T_d_n, const geom::Pose& T_d_n_expected) {
  // The twist about z of the relative rotation (swing-twist decomposition).
  const Eigen::Matrix3d R = T_d_n_expected.linear().transpose() * T_d_n.linear();
  GripDeviation g;
  g.slide = std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1));
  geom::Pose unslid = T_d_n;
  unslid.linear() = T_d_n.linear() * Eigen::AngleAxisd(-g.slide, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  g.residual = geom::poseError(unslid, T_d_n_expected);
  return g;
}

}  // namespace stentsew::vision
