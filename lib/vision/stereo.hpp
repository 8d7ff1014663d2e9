#pragma once
// Stereo: triangulation of corners seen by both cameras, and the body pose from both
// images. Frames: l = c the left camera, r the right camera (StereoCamera::T_l_r), b body.
// The body pose is estimated in each image (rigid_body_pose.hpp) for a consensus start,
// then refined jointly by minimising the reprojection error over every inlier corner in
// both images (the right image's residuals through T_r_b = inverse(T_l_r) * T_l_b); the
// baseline makes depth observable beyond what the marker's size in one image gives.
#include <optional>
#include <vector>

#include "vision/rigid_body_pose.hpp"

namespace stentsew::vision {

struct TriangulatedCorner {
  int id = -1, corner = 0;      // marker id, corner index (OpenCV order)
  Eigen::Vector3d p_l;          // m, in the left camera
  double reprojection_px = 0;   // RMS over both images
};

// Linear (DLT on undistorted rays) then Gauss-Newton on both images' reprojection error.
// nullopt when the point is behind either camera or the rays are nearly parallel.
std::optional<Eigen::Vector3d> triangulate(const StereoCamera& stereo, const Eigen::Vector2d& px_l,
                                           const Eigen::Vector2d& px_r);

// Corners of markers with the same id seen once in each image.
std::vector<TriangulatedCorner> triangulateMarkers(const StereoCamera& stereo,
                                                   const std::vector<MarkerObservation>& left,
                                                   const std::vector<MarkerObservation>& right);

// T_c_b = T_l_b. Markers seen by one camera only still contribute their corners.
BodyPose estimateBodyPoseStereo(const MarkerBody& body, const std::vector<MarkerObservation>& left,
                                const std::vector<MarkerObservation>& right,
                                const StereoCamera& stereo, const BodyPoseOptions& options = {});

}  // namespace stentsew::vision
