#include "vision/rigid_body_pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vision/marker_pose.hpp"
#include "vision/pose_refinement.hpp"

namespace stentsew::vision {
namespace {

struct Seen {
  const MarkerObservation* obs;
  const BodyMarker* marker;
};

// RMS of one marker's corners under T_c_b; infinite when the marker would face away from
// the camera (it could not have been seen) or lie behind it.
double markerRms(const Seen& s, const geom::Pose& T_c_b, const CameraModel& camera) {
  const geom::Pose T_c_mk = T_c_b * s.marker->T_b_mk;
  const Eigen::Vector3d centre = T_c_mk.translation();
  if (centre.z() <= 0 || T_c_mk.linear().col(2).dot(centre) >= 0)
    return std::numeric_limits<double>::infinity();
  const auto c = s.marker->corners();
  return reprojectionRms({c.begin(), c.end()}, {s.obs->corners.begin(), s.obs->corners.end()},
                         T_c_b, camera);
}

}  // namespace

double refineBodyPose(const std::vector<Eigen::Vector3d>& points_b,
                      const std::vector<Eigen::Vector2d>& pixels, const CameraModel& camera,
                      geom::Pose& T_c_b, int max_iterations, Eigen::Matrix<double, 6, 6>* covariance) {
  const RefinementResult r = refinePose({RefinementView{&camera, geom::Pose::Identity(), points_b, pixels}},
                                        T_c_b, max_iterations);
  if (covariance) *covariance = r.covariance;
  return r.rms;
}

BodyPose estimateBodyPose(const MarkerBody& body, const std::vector<MarkerObservation>& markers,
                          const CameraModel& camera, const BodyPoseOptions& options) {
  BodyPose out;
  std::vector<Seen> seen;
  for (const auto& m : markers)
    if (const BodyMarker* bm = body.find(m.id)) seen.push_back({&m, bm});
  if (seen.empty()) {
    out.message = "no marker of " + body.name + " seen";
    return out;
  }

  // Hypotheses: both IPPE solutions of every seen marker.
  struct Hypothesis {
    geom::Pose T_c_b;
    int support = 0;
    double cost = 0;
    bool ambiguous_single = false;
    double ambiguity_angle = 0;  // rad between the marker's two solutions
  };
  std::vector<Hypothesis> hyps;
  for (const Seen& s : seen) {
    const MarkerPose mp = estimateMarkerPose(*s.obs, s.marker->length, camera);
    if (!mp.ok) continue;
    const geom::Pose T_mk_b = s.marker->T_b_mk.inverse();
    const double angle = geom::poseError(mp.T_c_mk, mp.T_c_mk_alt).rotation;
    hyps.push_back({mp.T_c_mk * T_mk_b, 0, 0, mp.ambiguous, angle});
    if (angle > 1e-3) hyps.push_back({mp.T_c_mk_alt * T_mk_b, 0, 0, mp.ambiguous, angle});
  }
  if (hyps.empty()) {
    out.message = "no valid marker pose for " + body.name;
    return out;
  }
  const double cap = options.inlier_px * options.inlier_px;
  for (auto& h : hyps) {
    for (const Seen& s : seen) {
      const double e = markerRms(s, h.T_c_b, camera);
      if (e < options.inlier_px) ++h.support;
      h.cost += std::min(e * e, cap);
    }
  }
  const auto better = [&](const Hypothesis& a, const Hypothesis& b) {
    if (a.support != b.support) return a.support > b.support;
    if (options.prior_T_c_b) {
      const auto ea = geom::poseError(a.T_c_b, *options.prior_T_c_b);
      const auto eb = geom::poseError(b.T_c_b, *options.prior_T_c_b);
      if (std::abs(ea.rotation - eb.rotation) > 1e-3) return ea.rotation < eb.rotation;
    }
    return a.cost < b.cost;
  };
  const Hypothesis best = *std::min_element(hyps.begin(), hyps.end(), better);
  if (best.support == 0) {
    out.message = "no pose of " + body.name + " agrees with its markers";
    for (const Seen& s : seen) out.markers_rejected.push_back(s.obs->id);
    return out;
  }

  geom::Pose T = best.T_c_b;
  std::vector<char> inlier(seen.size());
  for (std::size_t i = 0; i < seen.size(); ++i)
    inlier[i] = markerRms(seen[i], T, camera) < options.inlier_px;
  RefinementResult r;
  for (int round = 0; round < 3; ++round) {
    RefinementView view{&camera, geom::Pose::Identity(), {}, {}};
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (!inlier[i]) continue;
      const auto c = seen[i].marker->corners();
      view.points_b.insert(view.points_b.end(), c.begin(), c.end());
      view.pixels.insert(view.pixels.end(), seen[i].obs->corners.begin(), seen[i].obs->corners.end());
    }
    if (view.points_b.empty()) break;
    r = refinePose({view}, T, options.max_iterations);
    bool changed = false;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      const bool keep = markerRms(seen[i], T, camera) <= options.max_reprojection_px;
      if (keep != static_cast<bool>(inlier[i])) changed = true;
      inlier[i] = keep;
    }
    if (!changed) break;
  }
  for (std::size_t i = 0; i < seen.size(); ++i)
    (inlier[i] ? out.markers_used : out.markers_rejected).push_back(seen[i].obs->id);
  if (out.markers_used.empty()) {
    out.message = "every marker of " + body.name + " reprojects worse than " +
                  std::to_string(options.max_reprojection_px) + " px";
    return out;
  }
  // One face (or coplanar faces) seen nearly frontally: two poses explain it.
  bool planar = true;
  const BodyMarker* first = nullptr;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (!inlier[i]) continue;
    if (!first) first = seen[i].marker;
    else if (first->T_b_mk.linear().col(2).dot(seen[i].marker->T_b_mk.linear().col(2)) < 0.9999)
      planar = false;
  }
  if (planar && best.ambiguous_single && best.ambiguity_angle > options.max_ambiguity_angle &&
      !options.allow_ambiguous_single && !options.prior_T_c_b) {
    out.message = "pose of " + body.name + " is ambiguous (one marker plane seen nearly frontally)";
    return out;
  }
  out.ok = true;
  out.T_c_b = T;
  out.reprojection_rms = r.rms;
  out.covariance = r.covariance;
  return out;
}

}  // namespace stentsew::vision
