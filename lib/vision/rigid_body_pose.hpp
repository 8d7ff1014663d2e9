#pragma once
// Pose of a marker-carrying rigid body (an adaptor) from all of its markers seen in one
// image (paper Section III-C): each seen marker gives one or two hypotheses T_c_b (its IPPE
// solutions, T_c_b = T_c_mk * inverse(T_b_mk)); every hypothesis is scored by how many
// markers' corners it reprojects within `inlier_px`; the best-supported one is refined by
// Gauss-Newton/LM on SE(3) over all inlier corners (minimising the distorted-image
// reprojection error); markers whose corners stay off by more than `max_reprojection_px`
// are rejected and the refinement repeated. Robust to a wrong (foreign, misdetected) or
// ambiguous marker as long as a majority of the body's seen markers agree.
// Frames: c camera, b body (MarkerBody), mk marker. Units m, px.
#include <cmath>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "vision/camera_model.hpp"
#include "vision/marker_body.hpp"
#include "vision/marker_detector.hpp"

namespace stentsew::vision {

struct BodyPoseOptions {
  double max_reprojection_px = 2.0;  // a marker's RMS beyond this after refinement: rejected
  double inlier_px = 4.0;            // hypothesis support: a marker's RMS within this
  int max_iterations = 20;           // Gauss-Newton/LM per refinement
  // A single (or all-coplanar) seen marker: accept its pose only when IPPE is unambiguous,
  // unless allow_ambiguous_single is set (then the lower-error solution is taken).
  bool allow_ambiguous_single = false;
  // ... an ambiguous marker whose two solutions are closer than this (a face seen almost
  // frontally: both are nearly frontal) is accepted; the error is bounded by it.
  double max_ambiguity_angle = 4 * M_PI / 180;  // rad
  // With a prior (e.g. the tracker's prediction), hypotheses are ranked by support, then by
  // closeness to it.
  const geom::Pose* prior_T_c_b = nullptr;
};

struct BodyPose {
  bool ok = false;
  std::string message;  // why not ok (no marker of the body seen, all rejected, ambiguous)
  geom::Pose T_c_b = geom::Pose::Identity();
  std::vector<int> markers_used, markers_rejected;  // ids
  double reprojection_rms = 0;  // px over all used corners (both images for stereo)
  // 6x6 covariance of the pose in the tangent space (rotation first, then translation;
  // left perturbation T_c_b <- exp(xi) T_c_b), from the Gauss-Newton normal equations with
  // the residual variance; for the Kalman filter's measurement noise.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

BodyPose estimateBodyPose(const MarkerBody& body, const std::vector<MarkerObservation>& markers,
                          const CameraModel& camera, const BodyPoseOptions& options = {});

// Refinement only (no hypotheses): minimise the reprojection error of body-frame points
// over T_c_b from `T_c_b_init`, LM on SE(3). Returns the RMS (px). Used by the tracker.
double refineBodyPose(const std::vector<Eigen::Vector3d>& points_b,
                      const std::vector<Eigen::Vector2d>& pixels, const CameraModel& camera,
                      geom::Pose& T_c_b, int max_iterations = 20,
                      Eigen::Matrix<double, 6, 6>* covariance = nullptr);

}  // namespace stentsew::vision
