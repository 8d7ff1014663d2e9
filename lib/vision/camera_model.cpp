#include "vision/camera_model.hpp"

#include <opencv2/core/eigen.hpp>

namespace stentsew::vision {

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xn) const {
  const Eigen::VectorXd& d = distortion;
  const auto c = [&](int i) { return i < d.size() ? d[i] : 0.0; };
  const double x = xn.x(), y = xn.y(), r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + c(0) * r2 + c(1) * r4 + c(4) * r6) / (1 + c(5) * r2 + c(6) * r4 + c(7) * r6);
  return {x * radial + 2 * c(2) * x * y + c(3) * (r2 + 2 * x * x) + c(8) * r2 + c(9) * r4,
          y * radial + c(2) * (r2 + 2 * y * y) + 2 * c(3) * x * y + c(10) * r2 + c(11) * r4};
}

Eigen::Vector2d CameraModel::undistortPixel(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xd((px.x() - K(0, 2) - K(0, 1) * (px.y() - K(1, 2)) / K(1, 1)) / K(0, 0),
                           (px.y() - K(1, 2)) / K(1, 1));
  Eigen::Vector2d x = xd;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d step = xd - distort(x);
    x += step;
    if (step.squaredNorm() < 1e-24) break;
  }
  return x;
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p_c) const {
  const Eigen::Vector2d xd = distort(p_c.head<2>() / p_c.z());
  return {K(0, 0) * xd.x() + K(0, 1) * xd.y() + K(0, 2), K(1, 1) * xd.y() + K(1, 2)};
}

Eigen::Vector3d CameraModel::ray(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d x = undistortPixel(px);
  return Eigen::Vector3d(x.x(), x.y(), 1).normalized();
}

bool CameraModel::inImage(const Eigen::Vector2d& px, double margin) const {
  return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() <= width - 0.5 - margin &&
         px.y() <= height - 0.5 - margin;
}

cv::Mat CameraModel::cvK() const {
  cv::Mat k;
  cv::eigen2cv(K, k);
  return k;
}

cv::Mat CameraModel::cvDistortion() const {
  cv::Mat d(1, static_cast<int>(distortion.size()), CV_64F);
  for (int i = 0; i < distortion.size(); ++i) d.at<double>(0, i) = distortion[i];
  return d;
}

}  // namespace stentsew::vision
