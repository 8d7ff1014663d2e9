#include "vision/camera_model.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace stentsew::vision {
namespace {

CameraModel distortedCamera(int n_coeffs) {
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 1010, 0, 318.5, 0, 1005, 242.25, 0, 0, 1;
  Eigen::VectorXd d(12);
  d << -0.21, 0.12, 0.0012, -0.0008, -0.03, 0.01, -0.004, 0.002, 0.001, -0.0005, 0.0007, 0.0002;
  cam.distortion = d.head(n_coeffs);
  return cam;
}

// Our projection agrees with OpenCV's projectPoints for every supported coefficient count.
TEST(CameraModel, ProjectMatchesOpenCvAndUndistortInvertsIt) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n : {4, 5, 8, 12}) {
    const CameraModel cam = distortedCamera(n);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 200; ++i) pts.emplace_back(0.12 * u(rng), 0.09 * u(rng), 0.45 + 0.1 * u(rng));
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.cvK(), cam.cvDistortion(), ref);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d p(pts[i].x, pts[i].y, pts[i].z);
      const Eigen::Vector2d px = cam.project(p);
      EXPECT_NEAR(px.x(), ref[i].x, 1e-9);
      EXPECT_NEAR(px.y(), ref[i].y, 1e-9);
      EXPECT_LT((cam.ray(px) - p.normalized()).norm(), 1e-10);
    }
  }
}

}  // namespace
}  // namespace stentsew::vision
