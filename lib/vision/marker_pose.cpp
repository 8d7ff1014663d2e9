#include "vision/marker_pose.hpp"

#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "vision/marker_body.hpp"
#include "vision/pose_refinement.hpp"

namespace stentsew::vision {
namespace {

geom::Pose fromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Re(i, j) = R.at<double>(i, j);
  return geom::makePose(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

}  // namespace

double reprojectionRms(const std::vector<Eigen::Vector3d>& points_b,
                       const std::vector<Eigen::Vector2d>& pixels, const geom::Pose& T_c_b,
                       const CameraModel& camera) {
  double sum = 0;
  for (std::size_t i = 0; i < points_b.size(); ++i) {
    const Eigen::Vector3d p = T_c_b * points_b[i];
    if (p.z() <= 1e-6) return std::numeric_limits<double>::infinity();
    sum += (camera.project(p) - pixels[i]).squaredNorm();
  }
  return points_b.empty() ? 0 : std::sqrt(sum / points_b.size());
}

MarkerPose estimateMarkerPose(const MarkerObservation& marker, double length,
                              const CameraModel& camera, const MarkerPoseOptions& options) {
  if (!(length > 0)) throw std::invalid_argument("estimateMarkerPose: marker length must be > 0");
  MarkerPose out;
  out.id = marker.id;
  const auto corners = markerCorners(length);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int k = 0; k < 4; ++k) {
    object.emplace_back(corners[k].x(), corners[k].y(), corners[k].z());
    const Eigen::Vector2d xn = camera.undistortPixel(marker.corners[k]);
    image.emplace_back(xn.x(), xn.y());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(object, image, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvecs, tvecs,
                        false, cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return out;  // degenerate corners
  }
  RefinementView view{&camera, geom::Pose::Identity(),
                      std::vector<Eigen::Vector3d>(corners.begin(), corners.end()),
                      std::vector<Eigen::Vector2d>(marker.corners.begin(), marker.corners.end())};
  // IPPE's two solutions, each refined; the ambiguity is judged on the unrefined pair (the
  // refinement may carry both to the same minimum when the square is seen frontally).
  struct Solution {
    double rms_raw, rms;
    geom::Pose raw, refined;
  };
  std::vector<Solution> solutions;
  for (std::size_t s = 0; s < rvecs.size(); ++s) {
    const geom::Pose raw = fromRvecTvec(rvecs[s], tvecs[s]);
    if (!geom::isFinite(raw) || raw.translation().z() <= 0) continue;
    geom::Pose T = raw;
    const RefinementResult r = refinePose({view}, T, 10);
    if (!std::isfinite(r.rms)) continue;
    solutions.push_back({reprojectionRms(view.points_b, view.pixels, raw, camera), r.rms, raw, T});
  }
  if (solutions.empty()) return out;
  std::sort(solutions.begin(), solutions.end(),
            [](const Solution& a, const Solution& b) { return a.rms < b.rms; });
  out.ok = true;
  out.T_c_mk = solutions[0].refined;
  out.reprojection_rms = solutions[0].rms;
  if (solutions.size() > 1) {
    const bool merged = geom::poseError(solutions[0].refined, solutions[1].refined).rotation < 1e-3;
    out.T_c_mk_alt = merged ? solutions[1].raw : solutions[1].refined;
    out.reprojection_rms_alt = merged ? solutions[1].rms_raw : solutions[1].rms;
    const double lo = std::min(solutions[0].rms_raw, solutions[1].rms_raw);
    const double hi = std::max(solutions[0].rms_raw, solutions[1].rms_raw);
    out.ambiguous = hi < std::max(options.ambiguity_ratio * lo, options.ambiguity_px);
  } else {
    out.T_c_mk_alt = out.T_c_mk;
    out.reprojection_rms_alt = out.reprojection_rms;
  }
  return out;
}

}  // namespace stentsew::vision
