#include "vision/marker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vision/marker_pose.hpp"
#include <set>
#include <stdexcept>

namespace stentsew::vision {

const char* toString(TrackState s) {
  switch (s) {
    case TrackState::Detected: return "detected";
    case TrackState::Tracked: return "tracked";
    case TrackState::Lost: return "lost";
  }
  return "?";
}

const char* toString(LostReason r) {
  switch (r) {
    case LostReason::None: return "none";
    case LostReason::NotSeen: return "not seen";
    case LostReason::ForwardBackward: return "forward-backward check failed";
    case LostReason::LeftImage: return "left the image";
    case LostReason::Degenerate: return "degenerate quad";
    case LostReason::IdMismatch: return "id not confirmed at the tracked corners";
    case LostReason::PoseOutlier: return "inconsistent with the body pose";
    case LostReason::BodyLost: return "body lost";
  }
  return "?";
}

const TrackedMarker* TrackerOutput::marker(int id) const {
  for (const auto& m : markers)
    if (m.observation.id == id) return &m;
  return nullptr;
}

const TrackedBody* TrackerOutput::body(const std::string& name) const {
  for (const auto& b : bodies)
    if (b.name == name) return &b;
  return nullptr;
}

namespace {

MarkerDetectorOptions roiDetectorOptions(MarkerDetectorOptions o) {
  // ROI candidates are refined afterwards in the full image (refinement works in the
  // camera's undistorted coordinates, which an offset sub-image would break).
  o.refinement = CornerRefinement::None;
  return o;
}

cv::Point2f toCv(const Eigen::Vector2d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}
Eigen::Vector2d toEigen(const cv::Point2f& p) { return {p.x, p.y}; }

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Convex, consistently oriented, every side at least min_side.
bool wellFormed(const std::array<Eigen::Vector2d, 4>& c, double min_side) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e0 = c[(i + 1) % 4] - c[i], e1 = c[(i + 2) % 4] - c[(i + 1) % 4];
    if (e0.norm() < min_side) return false;
    const double z = cross2(e0, e1);
    const int s = z > 0 ? 1 : (z < 0 ? -1 : 0);
    if (s == 0 || (sign != 0 && s != sign)) return false;
    sign = s;
  }
  return true;
}

bool insideImage(const std::array<Eigen::Vector2d, 4>& c, const CameraModel& cam, double margin) {
  for (const auto& p : c)
    if (!cam.inImage(p, margin)) return false;
  return true;
}

}  // namespace

MarkerTracker::MarkerTracker(std::vector<MarkerBody> bodies, CameraModel camera,
                             MarkerTrackerOptions options, MarkerDetectorOptions detector)
    : bodies_(std::move(bodies)),
      camera_(std::move(camera)),
      options_(options),
      detector_(bodies_.empty() ? std::string("DICT_4X4_50") : bodies_.front().dictionary,
                detector, &camera_),
      roi_detector_(detector_.dictionary(), roiDetectorOptions(detector), &camera_) {
  if (bodies_.empty()) throw std::invalid_argument("MarkerTracker: no bodies to track");
  if (camera_.width <= 0 || camera_.height <= 0)
    throw std::invalid_argument("MarkerTracker: camera without an image size");
  if (options_.window < 5 || options_.window % 2 == 0 || options_.max_level < 0 ||
      options_.fb_threshold <= 0 || options_.min_inlier_corners < 3 ||
      options_.min_inlier_corners > 4 || options_.redetect_every < 0 || options_.lost_patience < 0 ||
      options_.lost_redetect_every < 0)
    throw std::invalid_argument(
        "MarkerTracker: window odd >= 5, max_level >= 0, fb_threshold > 0, "
        "min_inlier_corners 3 or 4, redetect_every, lost_patience, lost_redetect_every >= 0");
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    if (bodies_[b].dictionary != detector_.dictionary())
      throw std::invalid_argument("MarkerTracker: bodies " + bodies_.front().name + " and " +
                                  bodies_[b].name + " use different dictionaries");
    for (const BodyMarker& m : bodies_[b].markers)
      if (!body_of_id_.emplace(m.id, static_cast<int>(b)).second)
        throw std::invalid_argument("MarkerTracker: marker id " + std::to_string(m.id) +
                                    " is on more than one body");
  }
  dictionary_ = cv::aruco::getPredefinedDictionary(arucoDictionaryId(detector_.dictionary()));
  reset();
}

void MarkerTracker::reset() {
  prev_pyramid_.clear();
  tracks_.clear();
  last_pose_.assign(bodies_.size(), std::nullopt);
  frames_untracked_.assign(bodies_.size(), 0);
  frame_index_ = 0;
}

std::vector<MarkerObservation> MarkerTracker::detectIn(const cv::Mat& grey, const cv::Rect& roi) const {
  std::vector<MarkerObservation> found = roi_detector_.detect(grey(roi));
  for (auto& m : found) {
    for (auto& c : m.corners) c += Eigen::Vector2d(roi.x, roi.y);
    if (options_.refine_corners) detector_.refineMarker(grey, m);
  }
  return found;
}

// Reads the marker's cells at the given corners (a perspective warp of the quad onto a
// (n + 2) x (n + 2) grid, n the dictionary's marker size, Otsu threshold) and compares them
// with the id's code in the dictionary, in the marker's own orientation.
bool MarkerTracker::verifyId(const cv::Mat& grey, const MarkerObservation& m) const {
  const int n = dictionary_->markerSize, cells = n + 2, cell_px = 5, side = cells * cell_px;
  // Outer corners of the border -> edges of the canonical square (pixel centres at integers).
  const cv::Point2f src[4] = {toCv(m.corners[0]), toCv(m.corners[1]), toCv(m.corners[2]),
                              toCv(m.corners[3])};
  const float lo = -0.5f, hi = side - 0.5f;
  const cv::Point2f dst[4] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  cv::Mat canonical;
  cv::warpPerspective(grey, canonical, cv::getPerspectiveTransform(src, dst), cv::Size(side, side),
                      cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat binary;
  cv::threshold(canonical, binary, 0, 1, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::Mat bits(n, n, CV_8UC1);
  int border_errors = 0;
  for (int r = 0; r < cells; ++r)
    for (int c = 0; c < cells; ++c) {
      // The central 3 x 3 pixels of the cell.
      const cv::Rect centre(c * cell_px + 1, r * cell_px + 1, cell_px - 2, cell_px - 2);
      const bool white = cv::countNonZero(binary(centre)) * 2 > centre.area();
      if (r == 0 || c == 0 || r == cells - 1 || c == cells - 1)
        border_errors += white;
      else
        bits.at<uchar>(r - 1, c - 1) = white ? 1 : 0;
    }
  const cv::Mat expected =
      cv::aruco::Dictionary::getBitsFromByteList(dictionary_->bytesList.rowRange(m.id, m.id + 1), n);
  const int errors = cv::countNonZero(bits != expected);
  const int allowed = static_cast<int>(std::floor(options_.max_id_bit_errors * n * n));
  return errors <= allowed && border_errors <= 2;
}

// Levenberg-Marquardt over all corners from the last pose; ok only when every marker
// reprojects within the body estimator's max_reprojection_px (else the caller falls back to
// the full hypothesis search, which also rejects inconsistent markers).
BodyPose MarkerTracker::refineFromPrior(const MarkerBody& body, const std::vector<MarkerObservation>& obs,
                                        const geom::Pose& prior) const {
  BodyPose out;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  for (const MarkerObservation& o : obs) {
    const auto corners = body.find(o.id)->corners();
    for (int i = 0; i < 4; ++i) {
      points.push_back(corners[i]);
      pixels.push_back(o.corners[i]);
    }
  }
  geom::Pose T = prior;
  out.reprojection_rms = refineBodyPose(points, pixels, camera_, T, options_.body_pose.max_iterations, &out.covariance);
  if (!geom::isFinite(T) || !(out.reprojection_rms <= options_.body_pose.max_reprojection_px)) return out;
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const std::vector<Eigen::Vector3d> p(points.begin() + 4 * k, points.begin() + 4 * k + 4);
    const std::vector<Eigen::Vector2d> q(pixels.begin() + 4 * k, pixels.begin() + 4 * k + 4);
    if (!(reprojectionRms(p, q, T, camera_) <= options_.body_pose.max_reprojection_px)) return out;
    out.markers_used.push_back(obs[k].id);
  }
  out.ok = true;
  out.T_c_b = T;
  return out;
}

TrackerOutput MarkerTracker::update(const cv::Mat& grey, double timestamp) {
  if (grey.empty() || grey.type() != CV_8UC1 || grey.cols != camera_.width || grey.rows != camera_.height)
    throw std::invalid_argument("MarkerTracker::update: expected an 8-bit grey image of " +
                                std::to_string(camera_.width) + " x " + std::to_string(camera_.height));
  TrackerOutput output;
  output.timestamp = timestamp;
  output.frame_index = frame_index_;

  const cv::Size window(options_.window, options_.window);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(grey, pyramid, window, options_.max_level, true);

  // Every marker of every body starts as Lost / NotSeen.
  std::map<int, TrackedMarker> markers;
  for (const MarkerBody& body : bodies_)
    for (const BodyMarker& bm : body.markers) {
      TrackedMarker& tm = markers[bm.id];
      tm.observation.id = bm.id;
      tm.body = body.name;
    }

  // 2-3. KLT with the forward-backward check on all tracked corners at once.
  std::map<int, Track> tracks;
  if (!prev_pyramid_.empty() && !tracks_.empty()) {
    std::vector<cv::Point2f> prev, next, back;
    std::vector<int> ids;
    for (const auto& [id, track] : tracks_) {
      ids.push_back(id);
      for (const auto& c : track.obs.corners) prev.push_back(toCv(c));
    }
    std::vector<uchar> status_f, status_b;
    std::vector<float> err;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options_.lk_iterations, options_.lk_epsilon);
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, prev, next, status_f, err, window,
                             options_.max_level, criteria);
    back = prev;  // initial guess for the backward pass
    cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, next, back, status_b, err, window,
                             options_.max_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const int id = ids[k];
      TrackedMarker& tm = markers[id];
      const Track& old = tracks_.at(id);
      std::array<bool, 4> inlier{};
      tm.fb_inliers = 0;
      tm.fb_max_error = 0;
      for (int i = 0; i < 4; ++i) {
        const std::size_t j = 4 * k + i;
        const double fb = std::hypot(back[j].x - prev[j].x, back[j].y - prev[j].y);
        tm.fb_errors[i] = status_f[j] && status_b[j] ? fb : INFINITY;
        if (status_f[j] && status_b[j]) tm.fb_max_error = std::max(tm.fb_max_error, fb);
        inlier[i] = status_f[j] && status_b[j] && fb <= options_.fb_threshold;
        tm.fb_inliers += inlier[i];
      }
      if (tm.fb_inliers < options_.min_inlier_corners) {
        tm.reason = LostReason::ForwardBackward;
        continue;
      }
      MarkerObservation obs;
      obs.id = id;
      for (int i = 0; i < 4; ++i) obs.corners[i] = toEigen(next[4 * k + i]);
      if (tm.fb_inliers == 3) {
        // The fourth corner from the affine map of the other three.
        int miss = 0;
        while (inlier[miss]) ++miss;
        std::vector<cv::Point2f> from, to;
        for (int i = 0; i < 4; ++i)
          if (i != miss) {
            from.push_back(prev[4 * k + i]);
            to.push_back(next[4 * k + i]);
          }
        const cv::Mat A = cv::getAffineTransform(from, to);
        const Eigen::Vector2d p = old.obs.corners[miss];
        obs.corners[miss] = {A.at<double>(0, 0) * p.x() + A.at<double>(0, 1) * p.y() + A.at<double>(0, 2),
                             A.at<double>(1, 0) * p.x() + A.at<double>(1, 1) * p.y() + A.at<double>(1, 2)};
      }
      if (!insideImage(obs.corners, camera_, options_.border_margin)) {
        tm.reason = LostReason::LeftImage;
        continue;
      }
      if (!wellFormed(obs.corners, options_.min_marker_side)) {
        tm.reason = LostReason::Degenerate;
        continue;
      }
      if (options_.refine_corners) {
        MarkerObservation refined = obs;
        // Keep the refinement only when it stays near the tracked corners.
        if (detector_.refineMarker(grey, refined)) {
          bool near = true;
          for (int i = 0; i < 4; ++i) near = near && (refined.corners[i] - obs.corners[i]).norm() <= 2.0;
          if (near) obs = refined;
        }
      }
      if (options_.verify_id && !verifyId(grey, obs)) {
        tm.reason = LostReason::IdMismatch;
        continue;
      }
      tm.observation = obs;
      tm.state = TrackState::Tracked;
      tm.reason = LostReason::None;
      tm.frames_tracked = old.frames_tracked + 1;
      tracks[id] = {obs, tm.frames_tracked};
    }
  }

  // 4. Re-detection.
  const bool scheduled = frame_index_ == 0 || tracks.empty() ||
                         (options_.redetect_every > 0 && frame_index_ % options_.redetect_every == 0);
  const auto bodyTracked = [&](std::size_t b) {
    for (const BodyMarker& bm : bodies_[b].markers)
      if (tracks.count(bm.id)) return true;
    return false;
  };
  bool full = scheduled;
  for (std::size_t b = 0; b < bodies_.size() && !full; ++b) {
    const long n = frames_untracked_[b];
    full = !bodyTracked(b) && (n < options_.lost_patience || options_.lost_redetect_every <= 1 ||
                               (n - options_.lost_patience) % options_.lost_redetect_every == 0);
  }
  std::vector<MarkerObservation> detections;
  if (full) {
    detections = detector_.detect(grey);
    output.full_detection = true;
  } else {
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      if (!last_pose_[b]) continue;
      cv::Rect2d box;
      bool have = false;
      for (const BodyMarker& bm : bodies_[b].markers) {
        if (tracks.count(bm.id)) continue;
        const geom::Pose T_c_mk = *last_pose_[b] * bm.T_b_mk;
        const Eigen::Vector3d to_camera = -T_c_mk.translation().normalized();
        if (T_c_mk.translation().z() <= 0 ||
            T_c_mk.linear().col(2).dot(to_camera) < std::cos(options_.max_view_angle))
          continue;
        std::array<Eigen::Vector2d, 4> px;
        const auto corners = bm.corners();
        for (int i = 0; i < 4; ++i) px[i] = camera_.project(*last_pose_[b] * corners[i]);
        if (!insideImage(px, camera_, 0)) continue;
        double x0 = px[0].x(), x1 = x0, y0 = px[0].y(), y1 = y0;
        for (const auto& p : px) {
          x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
          y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
        }
        const double pad = std::max<double>(options_.roi_min_padding,
                                            options_.roi_margin * std::max(x1 - x0, y1 - y0));
        const cv::Rect2d r(x0 - pad, y0 - pad, x1 - x0 + 2 * pad, y1 - y0 + 2 * pad);
        box = have ? (box | r) : r;
        have = true;
      }
      if (!have) continue;
      const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(box.x)), static_cast<int>(std::floor(box.y))),
                                    cv::Point(static_cast<int>(std::ceil(box.x + box.width)),
                                              static_cast<int>(std::ceil(box.y + box.height)))) &
                           cv::Rect(0, 0, grey.cols, grey.rows);
      if (roi.width < 16 || roi.height < 16) continue;
      ++output.roi_detections;
      for (const MarkerObservation& m : detectIn(grey, roi)) detections.push_back(m);
    }
  }
  for (const MarkerObservation& m : detections) {
    auto it = markers.find(m.id);
    if (it == markers.end()) continue;  // not on any body
    TrackedMarker& tm = it->second;
    if (tm.state == TrackState::Detected) continue;  // duplicate id: the first one wins
    // Only a scheduled re-detection re-anchors a marker that is being tracked; otherwise
    // detections add the markers that are not.
    if (tm.state == TrackState::Tracked && !scheduled) continue;
    tm.observation = m;
    tm.state = TrackState::Detected;
    tm.reason = LostReason::None;
    tm.frames_tracked = 0;
    tracks[m.id] = {m, 0};
  }

  // 5. Body poses.
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const MarkerBody& body = bodies_[b];
    TrackedBody tb;
    tb.name = body.name;
    std::vector<MarkerObservation> obs;
    bool detected = false;
    for (const BodyMarker& bm : body.markers) {
      const TrackedMarker& tm = markers.at(bm.id);
      if (tm.state == TrackState::Lost) continue;
      obs.push_back(tm.observation);
      detected = detected || tm.state == TrackState::Detected;
    }
    if (obs.empty()) {
      tb.reason = "no marker of the body detected or tracked";
      last_pose_[b].reset();
      output.bodies.push_back(tb);
      continue;
    }
    if (!options_.estimate_body_poses) {
      tb.state = detected ? TrackState::Detected : TrackState::Tracked;
      output.bodies.push_back(tb);
      continue;
    }
    // Strongly foreshortened markers (judged with the last pose) have the least accurate
    // corners: they are tracked but left out of the pose unless nothing else is seen.
    if (last_pose_[b] && options_.max_pose_view_angle < M_PI / 2) {
      std::vector<MarkerObservation> frontal;
      for (const MarkerObservation& o : obs) {
        const geom::Pose T_c_mk = *last_pose_[b] * body.find(o.id)->T_b_mk;
        const Eigen::Vector3d to_camera = -T_c_mk.translation().normalized();
        if (T_c_mk.linear().col(2).dot(to_camera) >= std::cos(options_.max_pose_view_angle))
          frontal.push_back(o);
      }
      if (!frontal.empty()) obs = std::move(frontal);
    }
    bool all_tracked = true;
    for (const MarkerObservation& o : obs) all_tracked = all_tracked && markers.at(o.id).state == TrackState::Tracked;
    if (last_pose_[b] && all_tracked && options_.refine_from_last_pose)
      tb.pose = refineFromPrior(body, obs, *last_pose_[b]);
    if (!tb.pose.ok) {
      BodyPoseOptions po = options_.body_pose;
      if (last_pose_[b]) po.prior_T_c_b = &*last_pose_[b];
      tb.pose = estimateBodyPose(body, obs, camera_, po);
    }
    if (!tb.pose.ok) {
      tb.reason = tb.pose.message;
      last_pose_[b].reset();
      output.bodies.push_back(tb);
      continue;
    }
    for (int id : tb.pose.markers_rejected) {
      TrackedMarker& tm = markers.at(id);
      tm.state = TrackState::Lost;
      tm.reason = LostReason::PoseOutlier;
      tracks.erase(id);
    }
    detected = false;
    for (int id : tb.pose.markers_used) detected = detected || markers.at(id).state == TrackState::Detected;
    tb.state = detected ? TrackState::Detected : TrackState::Tracked;
    last_pose_[b] = tb.pose.T_c_b;
    output.bodies.push_back(tb);
  }

  for (const auto& [id, tm] : markers) {
    output.markers.push_back(tm);
    if (tm.state != TrackState::Lost) output.observations.push_back(tm.observation);
  }
  for (std::size_t b = 0; b < bodies_.size(); ++b) frames_untracked_[b] = bodyTracked(b) ? 0 : frames_untracked_[b] + 1;
  tracks_ = std::move(tracks);
  prev_pyramid_ = std::move(pyramid);
  ++frame_index_;
  return output;
}

}  // namespace stentsew::vision
