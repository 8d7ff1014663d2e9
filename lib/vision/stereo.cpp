#include "vision/stereo.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "vision/marker_pose.hpp"
#include "vision/pose_refinement.hpp"

namespace stentsew::vision {

std::optional<Eigen::Vector3d> triangulate(const StereoCamera& stereo, const Eigen::Vector2d& px_l,
                                           const Eigen::Vector2d& px_r) {
  const geom::Pose T_r_l = stereo.T_l_r.inverse();
  const Eigen::Vector2d xl = stereo.left.undistortPixel(px_l), xr = stereo.right.undistortPixel(px_r);
  // DLT: x cross (P X) = 0 for P_l = [I | 0], P_r = [R_r_l | t_r_l].
  Eigen::Matrix<double, 3, 4> Pl = Eigen::Matrix<double, 3, 4>::Zero(), Pr;
  Pl.leftCols<3>().setIdentity();
  Pr << T_r_l.linear(), T_r_l.translation();
  Eigen::Matrix4d A;
  A.row(0) = xl.x() * Pl.row(2) - Pl.row(0);
  A.row(1) = xl.y() * Pl.row(2) - Pl.row(1);
  A.row(2) = xr.x() * Pr.row(2) - Pr.row(0);
  A.row(3) = xr.y() * Pr.row(2) - Pr.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X[3]) < 1e-12) return std::nullopt;
  Eigen::Vector3d p = X.head<3>() / X[3];
  // Rays nearly parallel: depth undetermined.
  const Eigen::Vector3d rl = Eigen::Vector3d(xl.x(), xl.y(), 1).normalized();
  const Eigen::Vector3d rr = T_r_l.linear().transpose() * Eigen::Vector3d(xr.x(), xr.y(), 1).normalized();
  if (rl.cross(rr).norm() < 1e-5) return std::nullopt;
  // Gauss-Newton on the distorted reprojection error in both images.
  for (int it = 0; it < 10; ++it) {
    const Eigen::Vector3d pr = T_r_l * p;
    if (p.z() <= 0 || pr.z() <= 0) return std::nullopt;
    Eigen::Matrix<double, 4, 3> J;
    Eigen::Vector4d r;
    J.topRows<2>() = projectionJacobian(stereo.left, p);
    J.bottomRows<2>() = projectionJacobian(stereo.right, pr) * T_r_l.linear();
    r.head<2>() = stereo.left.project(p) - px_l;
    r.tail<2>() = stereo.right.project(pr) - px_r;
    const Eigen::Vector3d step = -(J.transpose() * J).ldlt().solve(J.transpose() * r);
    p += step;
    if (step.norm() < 1e-12) break;
  }
  if (p.z() <= 0 || (T_r_l * p).z() <= 0) return std::nullopt;
  return p;
}

std::vector<TriangulatedCorner> triangulateMarkers(const StereoCamera& stereo,
                                                   const std::vector<MarkerObservation>& left,
                                                   const std::vector<MarkerObservation>& right) {
  std::map<int, int> count_l, count_r;
  for (const auto& m : left) ++count_l[m.id];
  for (const auto& m : right) ++count_r[m.id];
  const geom::Pose T_r_l = stereo.T_l_r.inverse();
  std::vector<TriangulatedCorner> out;
  for (const auto& ml : left) {
    if (count_l[ml.id] != 1 || count_r[ml.id] != 1) continue;
    const MarkerObservation* mr = nullptr;
    for (const auto& m : right)
      if (m.id == ml.id) mr = &m;
    for (int k = 0; k < 4; ++k) {
      const auto p = triangulate(stereo, ml.corners[k], mr->corners[k]);
      if (!p) continue;
      const double e = std::sqrt(0.5 * ((stereo.left.project(*p) - ml.corners[k]).squaredNorm() +
                                        (stereo.right.project(T_r_l * *p) - mr->corners[k]).squaredNorm()));
      out.push_back({ml.id, k, *p, e});
    }
  }
  return out;
}

namespace {

struct ViewMarkers {
  const CameraModel* camera;
  geom::Pose T_v_l;
  std::vector<std::pair<const MarkerObservation*, const BodyMarker*>> seen;
  std::vector<char> inlier;
};

double rmsIn(const ViewMarkers& v, std::size_t i, const geom::Pose& T_l_b) {
  const auto& [obs, bm] = v.seen[i];
  const geom::Pose T_v_mk = v.T_v_l * T_l_b * bm->T_b_mk;
  if (T_v_mk.translation().z() <= 0 || T_v_mk.linear().col(2).dot(T_v_mk.translation()) >= 0)
    return std::numeric_limits<double>::infinity();
  const auto c = bm->corners();
  return reprojectionRms({c.begin(), c.end()}, {obs->corners.begin(), obs->corners.end()},
                         v.T_v_l * T_l_b, *v.camera);
}

}  // namespace

BodyPose estimateBodyPoseStereo(const MarkerBody& body, const std::vector<MarkerObservation>& left,
                                const std::vector<MarkerObservation>& right,
                                const StereoCamera& stereo, const BodyPoseOptions& options) {
  const geom::Pose T_r_l = stereo.T_l_r.inverse();
  // Starts: both IPPE solutions of every seen marker of the body, in either image.
  std::vector<geom::Pose> starts;
  int observations = 0;
  bool single_ambiguous = false;
  for (int side = 0; side < 2; ++side) {
    const CameraModel& cam = side == 0 ? stereo.left : stereo.right;
    for (const auto& m : side == 0 ? left : right) {
      const BodyMarker* bm = body.find(m.id);
      if (!bm) continue;
      ++observations;
      const MarkerPose mp = estimateMarkerPose(m, bm->length, cam);
      if (!mp.ok) continue;
      single_ambiguous = mp.ambiguous &&
                         geom::poseError(mp.T_c_mk, mp.T_c_mk_alt).rotation > options.max_ambiguity_angle;
      const geom::Pose to_left = side == 0 ? geom::Pose::Identity() : stereo.T_l_r;
      starts.push_back(to_left * mp.T_c_mk * bm->T_b_mk.inverse());
      starts.push_back(to_left * mp.T_c_mk_alt * bm->T_b_mk.inverse());
    }
  }
  if (observations == 0) {
    BodyPose out;
    out.message = "no marker of " + body.name + " seen in either image";
    return out;
  }
  if (observations == 1 && single_ambiguous && !options.allow_ambiguous_single && !options.prior_T_c_b) {
    BodyPose out;
    out.message = "pose of " + body.name + " is ambiguous (one marker seen in one image only)";
    return out;
  }

  std::array<ViewMarkers, 2> views{ViewMarkers{&stereo.left, geom::Pose::Identity(), {}, {}},
                                   ViewMarkers{&stereo.right, T_r_l, {}, {}}};
  for (const auto& m : left)
    if (const BodyMarker* bm = body.find(m.id)) views[0].seen.emplace_back(&m, bm);
  for (const auto& m : right)
    if (const BodyMarker* bm = body.find(m.id)) views[1].seen.emplace_back(&m, bm);

  BodyPose best;
  double best_score = -1;
  for (const geom::Pose& start : starts) {
    geom::Pose T = start;
    for (auto& v : views) {
      v.inlier.assign(v.seen.size(), 0);
      for (std::size_t i = 0; i < v.seen.size(); ++i) v.inlier[i] = rmsIn(v, i, T) < options.inlier_px;
    }
    RefinementResult r;
    for (int round = 0; round < 3; ++round) {
      std::vector<RefinementView> rv;
      for (const auto& v : views) {
        RefinementView x{v.camera, v.T_v_l, {}, {}};
        for (std::size_t i = 0; i < v.seen.size(); ++i) {
          if (!v.inlier[i]) continue;
          const auto c = v.seen[i].second->corners();
          x.points_b.insert(x.points_b.end(), c.begin(), c.end());
          x.pixels.insert(x.pixels.end(), v.seen[i].first->corners.begin(), v.seen[i].first->corners.end());
        }
        if (!x.points_b.empty()) rv.push_back(std::move(x));
      }
      if (rv.empty()) break;
      r = refinePose(rv, T, options.max_iterations);
      bool changed = false;
      for (auto& v : views)
        for (std::size_t i = 0; i < v.seen.size(); ++i) {
          const bool keep = rmsIn(v, i, T) <= options.max_reprojection_px;
          if (keep != static_cast<bool>(v.inlier[i])) changed = true;
          v.inlier[i] = keep;
        }
      if (!changed) break;
    }
    int used = 0;
    for (const auto& v : views)
      for (char c : v.inlier) used += c;
    double score = used - 1e-3 * std::min(r.rms, 100.0);
    if (options.prior_T_c_b && observations == 1)
      score -= 1e-6 * geom::poseError(T, *options.prior_T_c_b).rotation;
    if (used == 0 || score <= best_score) continue;
    best_score = score;
    best = BodyPose{};
    best.ok = true;
    best.T_c_b = T;
    best.reprojection_rms = r.rms;
    best.covariance = r.covariance;
    for (const auto& v : views)
      for (std::size_t i = 0; i < v.seen.size(); ++i) {
        auto& list = v.inlier[i] ? best.markers_used : best.markers_rejected;
        const int id = v.seen[i].first->id;
        if (std::find(list.begin(), list.end(), id) == list.end()) list.push_back(id);
      }
  }
  if (!best.ok) {
    best.message = "no stereo pose of " + body.name + " agrees with its markers";
    return best;
  }
  // An id used in one image but rejected in the other is reported as used.
  for (int id : best.markers_used)
    best.markers_rejected.erase(std::remove(best.markers_rejected.begin(), best.markers_rejected.end(), id),
                                best.markers_rejected.end());
  std::sort(best.markers_used.begin(), best.markers_used.end());
  std::sort(best.markers_rejected.begin(), best.markers_rejected.end());
  return best;
}

}  // namespace stentsew::vision
