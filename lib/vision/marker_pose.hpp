#pragma once
// Pose of one square marker from its four corners: IPPE for squares (Collins & Bartoli
// 2014, cv::solvePnPGeneric SOLVEPNP_IPPE_SQUARE) on the undistorted corners, both
// solutions refined by Levenberg-Marquardt on the reprojection error. A planar square is
// ambiguous when seen nearly frontally or small: the two IPPE solutions then reproject
// almost equally well, and `ambiguous` says so (the rigid-body estimator resolves it).
// Frames: c the camera (OpenCV), mk the marker (OpenCV aruco, marker_body.hpp). Units m, px.
#include "geom/pose.hpp"
#include "vision/camera_model.hpp"
#include "vision/marker_detector.hpp"

namespace stentsew::vision {

struct MarkerPoseOptions {
  // The second solution counts as a competitor when its RMS reprojection error is below
  // max(ambiguity_ratio * best, ambiguity_px).
  double ambiguity_ratio = 3.0;
  double ambiguity_px = 0.3;
};

struct MarkerPose {
  int id = -1;
  geom::Pose T_c_mk = geom::Pose::Identity();  // best solution (lowest reprojection error)
  double reprojection_rms = 0;                 // px, distorted image, of T_c_mk
  bool ambiguous = false;
  geom::Pose T_c_mk_alt = geom::Pose::Identity();  // the other IPPE solution
  double reprojection_rms_alt = 0;                 // px
  bool ok = false;  // false when PnP failed (degenerate corners, behind the camera)
};

// `length` the marker edge L (m, > 0).
MarkerPose estimateMarkerPose(const MarkerObservation& marker, double length,
                              const CameraModel& camera, const MarkerPoseOptions& options = {});

// RMS reprojection error (px) of body-frame points under T_c_b against distorted pixels.
double reprojectionRms(const std::vector<Eigen::Vector3d>& points_b,
                       const std::vector<Eigen::Vector2d>& pixels, const geom::Pose& T_c_b,
                       const CameraModel& camera);

}  // namespace stentsew::vision
