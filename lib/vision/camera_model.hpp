#pragma once
// A calibrated pinhole camera with OpenCV's lens distortion model, and a stereo pair.
// Camera frame c: OpenCV's (x right, y down, z along the optical axis); pixels (u, v) with
// (0, 0) at the centre of the top-left pixel. Distortion coefficients in OpenCV's order
// (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4]]]): 4, 5, 8 or 12 of them (the tilted
// model's 14 is not supported). Units: m, px.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geom/pose.hpp"

namespace stentsew::vision {

struct CameraModel {
  int width = 0, height = 0;  // px
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::VectorXd distortion = Eigen::VectorXd::Zero(5);

  // Normalised undistorted (x/z, y/z) -> normalised distorted coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Pixel -> normalised undistorted coordinates (fixed-point inversion of distort()).
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& px) const;
  // A point in c (z > 0) -> its distorted pixel.
  Eigen::Vector2d project(const Eigen::Vector3d& p_c) const;
  // The unit ray in c through a pixel.
  Eigen::Vector3d ray(const Eigen::Vector2d& px) const;
  bool inImage(const Eigen::Vector2d& px, double margin = 0) const;

  cv::Mat cvK() const;           // 3x3 CV_64F
  cv::Mat cvDistortion() const;  // 1xN CV_64F
};

// Left camera = the camera frame c; the right camera's pose in it.
struct StereoCamera {
  CameraModel left, right;
  geom::Pose T_l_r = geom::Pose::Identity();
  double rate = 20;  // frames/s
};

}  // namespace stentsew::vision
