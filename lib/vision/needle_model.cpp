#include "vision/needle_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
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

}  // namespace stentsew::vision
