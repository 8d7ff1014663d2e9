#include "vision/pose_refinement.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "geom/so3.hpp"

namespace stentsew::vision {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

geom::Pose perturb(const Vector6& xi, const geom::Pose& T) {
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d Rd =
      angle < 1e-15 ? Eigen::Matrix3d::Identity()
                    : Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  geom::Pose out;
  out.linear() = Rd * T.linear();
  out.translation() = Rd * T.translation() + xi.tail<3>();
  return out;
}

bool hasDistortion(const CameraModel& c) {
  return c.distortion.size() > 0 && c.distortion.cwiseAbs().maxCoeff() > 0;
}

// Sum of squared residuals; false when a point is behind its camera.
bool cost(const std::vector<RefinementView>& views, const geom::Pose& T_c_b, double& sum, int& n) {
  sum = 0;
  n = 0;
  for (const auto& v : views) {
    const geom::Pose T_v_b = v.T_v_c * T_c_b;
    for (std::size_t i = 0; i < v.points_b.size(); ++i) {
      const Eigen::Vector3d p = T_v_b * v.points_b[i];
      if (p.z() <= 1e-6) return false;
      sum += (v.camera->project(p) - v.pixels[i]).squaredNorm();
      ++n;
    }
  }
  return true;
}

}  // namespace

Eigen::Matrix<double, 2, 3> projectionJacobian(const CameraModel& camera, const Eigen::Vector3d& p) {
  const double iz = 1 / p.z();
  const Eigen::Vector2d xn = p.head<2>() * iz;
  Eigen::Matrix<double, 2, 3> dxn;
  dxn << iz, 0, -xn.x() * iz, 0, iz, -xn.y() * iz;
  Eigen::Matrix2d Dd = Eigen::Matrix2d::Identity();
  if (hasDistortion(camera)) {
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d a = xn, b = xn;
      a[j] += h;
      b[j] -= h;
      Dd.col(j) = (camera.distort(a) - camera.distort(b)) / (2 * h);
    }
  }
  Eigen::Matrix2d Kp;
  Kp << camera.K(0, 0), camera.K(0, 1), 0, camera.K(1, 1);
  return Kp * Dd * dxn;
}

RefinementResult refinePose(const std::vector<RefinementView>& views, geom::Pose& T_c_b,
                            int max_iterations) {
  RefinementResult result;
  double current = 0;
  int n = 0;
  if (!cost(views, T_c_b, current, n) || n == 0) {
    result.rms = std::numeric_limits<double>::infinity();
    return result;
  }
  double lambda = 1e-3;
  Matrix6 H;
  for (int it = 0; it < max_iterations; ++it) {
    result.iterations = it + 1;
    H.setZero();
    Vector6 g = Vector6::Zero();
    for (const auto& v : views) {
      const Eigen::Matrix3d R_v_c = v.T_v_c.linear();
      for (std::size_t i = 0; i < v.points_b.size(); ++i) {
        const Eigen::Vector3d p_c = T_c_b * v.points_b[i];
        const Eigen::Vector3d p_v = v.T_v_c * p_c;
        const Eigen::Vector2d r = v.camera->project(p_v) - v.pixels[i];
        Eigen::Matrix<double, 3, 6> dp;
        dp << -skew(p_c), Eigen::Matrix3d::Identity();
        const Eigen::Matrix<double, 2, 6> J = projectionJacobian(*v.camera, p_v) * R_v_c * dp;
        H += J.transpose() * J;
        g += J.transpose() * r;
      }
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Matrix6 A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-9);
      const Vector6 step = -A.ldlt().solve(g);
      const geom::Pose candidate = perturb(step, T_c_b);
      double c = 0;
      int m = 0;
      if (cost(views, candidate, c, m) && c < current) {
        const double gain = current - c;
        T_c_b = candidate;
        improved = true;
        lambda = std::max(lambda / 10, 1e-9);
        if (gain < 1e-9 * (1 + current) || step.norm() < 1e-10) result.converged = true;
        current = c;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) {
      result.converged = true;  // no descent direction left: at a minimum (to precision)
      break;
    }
    if (result.converged) break;
  }
  result.rms = std::sqrt(current / n);
  const double dof = std::max(1, 2 * n - 6);
  const double sigma2 = std::max(current / dof, 0.05 * 0.05);
  Eigen::FullPivLU<Matrix6> lu(H);
  if (lu.isInvertible()) result.covariance = sigma2 * lu.inverse();
  else result.covariance = Matrix6::Identity() * 1e6;
  return result;
}

}  // namespace stentsew::vision
