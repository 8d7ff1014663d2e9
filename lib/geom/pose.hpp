#pragma once
// Rigid poses. A pose is an Eigen::Isometry3d; T_a_b is the pose of frame b in frame a
// (the paper's ^aT_b), so T_a_c = T_a_b * T_b_c. Translations in metres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace stentsew::geom {

using Pose = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p);
// Quaternion (w, x, y, z) + position; the quaternion is normalised. Throws
// std::invalid_argument when its norm is not within 1e-3 of 1 or it is not finite.
Pose poseFromPQ(const Eigen::Vector3d& p, const Eigen::Vector4d& q_wxyz);
// Canonical unit quaternion of the rotation, w >= 0, as (w, x, y, z).
Eigen::Vector4d quaternionWxyz(const Eigen::Matrix3d& R);

// SE(3) tangent as [rho (translation part), omega (rotation vector)]: the decoupled
// (p, log R) parameterisation, not the screw one. Used for pose errors and GMM state.
Vector6d poseLog(const Pose& T);
Pose poseExp(const Vector6d& xi);

// Translation distance (m) and rotation angle (rad) between two poses.
struct PoseError {
  double translation = 0.0;
  double rotation = 0.0;
};
PoseError poseError(const Pose& T_a, const Pose& T_b);

// Geodesic interpolation: translation linearly, rotation by slerp; s in [0, 1].
Pose interpolate(const Pose& T_0, const Pose& T_1, double s);

// Right-handed frame from z and an approximate x (made orthogonal to z).
// Precondition: z and x_hint not parallel.
Eigen::Matrix3d frameFromZX(const Eigen::Vector3d& z, const Eigen::Vector3d& x_hint);

// Mean of rigid poses: the mean translation and the chordal L2 mean rotation (dominant
// eigenvector of sum q q^T over the unit quaternions). Precondition: not empty.
Pose meanPose(const std::vector<Pose>& poses);

bool isFinite(const Pose& T);

}  // namespace stentsew::geom
