#include "geom/pose.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

#include "geom/so3.hpp"

namespace stentsew::geom {

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

Pose poseFromPQ(const Eigen::Vector3d& p, const Eigen::Vector4d& q_wxyz) {
  if (!p.allFinite() || !q_wxyz.allFinite())
    throw std::invalid_argument("pose has non-finite values");
  const double n = q_wxyz.norm();
  if (std::abs(n - 1.0) > 1e-3)
    throw std::invalid_argument("quaternion norm " + std::to_string(n) + " is not 1");
  const Eigen::Quaterniond q(q_wxyz[0] / n, q_wxyz[1] / n, q_wxyz[2] / n, q_wxyz[3] / n);
  return makePose(q.toRotationMatrix(), p);
}

Eigen::Vector4d quaternionWxyz(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
  // Rounding residue (|c| <= 1e-16, e.g. the w of a half turn) is zeroed and the sign makes
  // the first non-zero component positive, so a write/read round trip gives the same numbers.
  for (int i = 0; i < 4; ++i)
    if (std::abs(v[i]) <= 1e-16) v[i] = 0;
  for (int i = 0; i < 4; ++i)
    if (std::abs(v[i]) > 1e-16) {
      if (v[i] < 0) v = -v;
      break;
    }
  return v;
}

Vector6d poseLog(const Pose& T) {
  Vector6d xi;
  xi.head<3>() = T.translation();
  xi.tail<3>() = logSO3(T.linear());
  return xi;
}

Pose poseExp(const Vector6d& xi) { return makePose(expSO3(xi.tail<3>()), xi.head<3>()); }

PoseError poseError(const Pose& T_a, const Pose& T_b) {
  PoseError e;
  e.translation = (T_a.translation() - T_b.translation()).norm();
  e.rotation = rotationAngle(T_a.linear().transpose() * T_b.linear());
  return e;
}

Pose interpolate(const Pose& T_0, const Pose& T_1, double s) {
  // Normalised when off unit length: a rotation estimated by a solver may be orthonormal
  // only to ~1e-6, and a running mean of such poses would otherwise drift away from the
  // rotations (exact rotations are left bit for bit as they were).
  const auto unit = [](Eigen::Quaterniond q) {
    if (std::abs(q.squaredNorm() - 1.0) > 1e-12) q.normalize();
    return q;
  };
  const Eigen::Quaterniond q0 = unit(Eigen::Quaterniond(T_0.linear())), q1 = unit(Eigen::Quaterniond(T_1.linear()));
  return makePose(q0.slerp(s, q1).toRotationMatrix(),
                  (1.0 - s) * T_0.translation() + s * T_1.translation());
}

Eigen::Matrix3d frameFromZX(const Eigen::Vector3d& z, const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d zn = z.normalized();
  const Eigen::Vector3d x = (x_hint - x_hint.dot(zn) * zn).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = zn.cross(x);
  R.col(2) = zn;
  return R;
}

bool isFinite(const Pose& T) { return T.matrix().allFinite(); }

Pose meanPose(const std::vector<Pose>& poses) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (const auto& T : poses) {
    p += T.translation();
    const Eigen::Vector4d q = quaternionWxyz(T.linear());
    M += q * q.transpose();
  }
  p /= static_cast<double>(poses.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d q = es.eigenvectors().col(3);
  return poseFromPQ(p, q / q.norm());
}

}  // namespace stentsew::geom
