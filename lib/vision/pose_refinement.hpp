#pragma once
// Levenberg-Marquardt on SE(3) over the reprojection error of body points in one or more
// calibrated views (a camera and the pose of the body's reference camera c in it). Shared by
// the marker, rigid-body and stereo estimators. Perturbation: T_c_b <- exp(xi) * T_c_b with
// xi = (omega, v) (rotation vector, then translation, in c); residuals in distorted pixels.
#include <vector>

#include "geom/pose.hpp"
#include "vision/camera_model.hpp"

namespace stentsew::vision {

struct RefinementView {
  const CameraModel* camera = nullptr;
  geom::Pose T_v_c = geom::Pose::Identity();  // reference camera c in this view's camera v
  std::vector<Eigen::Vector3d> points_b;      // m, body frame
  std::vector<Eigen::Vector2d> pixels;        // px, distorted, one per point
};

struct RefinementResult {
  double rms = 0;  // px over all points
  int iterations = 0;
  bool converged = false;
  // Covariance of xi at the solution: sigma^2 (J^T J)^-1, sigma^2 the residual variance
  // (at least (0.05 px)^2 so a perfect fit does not claim infinite precision).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

RefinementResult refinePose(const std::vector<RefinementView>& views, geom::Pose& T_c_b,
                            int max_iterations = 20);

// The 2 x 3 Jacobian of camera.project() at p (z > 0).
Eigen::Matrix<double, 2, 3> projectionJacobian(const CameraModel& camera, const Eigen::Vector3d& p);

}  // namespace stentsew::vision
