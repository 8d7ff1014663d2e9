// The tracker on rendered video (lib/sim renderer, default noise model) of the cell's three
// adaptors moving smoothly at realistic speeds: no lost or flipped body pose, poses and
// corners within bounds of the renderer's ground truth every frame, and markers turning
// into view are picked up by re-detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "vision/marker_tracker.hpp"
#include "vision/pose_filter.hpp"
#include "vision/tracking_scenes.hpp"

namespace stentsew::vision {
namespace {

constexpr double kDeg = M_PI / 180;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Fully in view, its face within 50 deg of the line of sight.
bool wellVisible(const sim::MarkerTruth& mt) {
  const Eigen::Vector3d to_cam = -mt.T_c_marker.translation().normalized();
  return mt.fullyVisible() && mt.T_c_marker.linear().col(2).dot(to_cam) > std::cos(50 * kDeg);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

struct SequenceStats {
  std::vector<double> pos, rot, corner;  // m, rad, px
  double max_pos = 0, max_rot = 0, max_corner = 0;
  int lost_body_frames = 0, tracked_markers = 0, detected_markers = 0, full_detections = 0;
  int visible_not_reported = 0, visible = 0;
};

// 20 fps, `frames` frames; the tracker's output against the renderer's truth.
SequenceStats runSequence(const std::vector<test::AdaptorMotion>& motions, int frames,
                          std::uint64_t seed, MarkerTrackerOptions options = {}) {
  const CameraModel cam = test::cellCamera();
  const sim::Renderer renderer(cam);
  MarkerTracker tracker(test::cellBodies(), cam, options);
  SequenceStats s;
  for (int k = 0; k < frames; ++k) {
    const double t = k / 20.0;
    const sim::Frame frame = renderer.render(test::sceneAt(motions, t), geom::Pose::Identity(), seed + k);
    const TrackerOutput out = tracker.update(frame.image, t);
    s.full_detections += out.full_detection;
    for (const sim::BodyTruth& truth : frame.bodies) {
      const TrackedBody* b = out.body(truth.name);
      // The body must be found when one of its markers is well visible.
      bool expected = false;
      for (const sim::MarkerTruth& mt : frame.markers) expected = expected || (mt.body == truth.name && wellVisible(mt));
      if (!expected) continue;
      if (!b || !b->pose.ok) {
        ++s.lost_body_frames;
        std::printf("frame %d: %s lost: %s\n", k, truth.name.c_str(), b ? b->reason.c_str() : "");
        continue;
      }
      const geom::PoseError e = geom::poseError(b->pose.T_c_b, truth.T_c_body);
      s.pos.push_back(e.translation);
      s.rot.push_back(e.rotation);
      s.max_pos = std::max(s.max_pos, e.translation);
      s.max_rot = std::max(s.max_rot, e.rotation);
    }
    for (const sim::MarkerTruth& mt : frame.markers) {
      const TrackedMarker* m = out.marker(mt.id);
      if (!m) {
        ADD_FAILURE() << "marker " << mt.id << " missing from the output";
        continue;
      }
      const bool well_visible = wellVisible(mt);
      s.visible += well_visible;
      if (m->state == TrackState::Lost) {
        s.visible_not_reported += well_visible;
        continue;
      }
      s.tracked_markers += m->state == TrackState::Tracked;
      s.detected_markers += m->state == TrackState::Detected;
      if (!mt.fullyVisible()) continue;
      for (int i = 0; i < 4; ++i) {
        const double d = (m->observation.corners[i] - mt.corners[i]).norm();
        s.corner.push_back(d);
        s.max_corner = std::max(s.max_corner, d);
      }
    }
  }
  return s;
}

void report(const char* what, const SequenceStats& s) {
  std::printf("%s: body pose median %.3f mm %.3f deg, max %.3f mm %.3f deg; corners median %.3f px, "
              "95%% %.3f px, max %.3f px; markers tracked %d, detected %d; full detections %d; well-visible "
              "markers not reported %d of %d\n",
              what, median(s.pos) * 1e3, median(s.rot) / kDeg, s.max_pos * 1e3, s.max_rot / kDeg,
              median(s.corner), percentile(s.corner, 0.95), s.max_corner, s.tracked_markers, s.detected_markers,
              s.full_detections, s.visible_not_reported, s.visible);
}

TEST(TrackingSequence, SmoothMotionOfThreeAdaptorsIsNeverLostOrFlipped) {
  for (std::uint64_t seed : {100u, 200u}) {
    const SequenceStats s = runSequence(test::cellMotions(), 60, seed);
    report("smooth 20 mm/s, 20 deg/s", s);
    EXPECT_EQ(s.lost_body_frames, 0);
    // Every frame: no flip (IPPE's other solution is tens of degrees away) and bounded
    // error; a body seen through one 20 mm marker at 0.45 m is ~1-2 mm uncertain in depth.
    EXPECT_LT(s.max_rot, 1.5 * kDeg);
    EXPECT_LT(s.max_pos, 2.5e-3);
    // The rigid-body accuracy (median 0.15 mm, 0.2 deg) up to the frames where a
    // body is seen through a single marker.
    EXPECT_LT(median(s.pos), 0.2e-3);
    EXPECT_LT(median(s.rot), 0.2 * kDeg);
    EXPECT_LT(median(s.corner), 0.1);
    EXPECT_LT(percentile(s.corner, 0.95), 0.5);
    EXPECT_LT(s.max_corner, 2.5);  // markers at ~70 deg, just turned into view
    // Tracking does the work between the scheduled re-detections.
    EXPECT_GT(s.tracked_markers, 3 * s.detected_markers);
    EXPECT_LE(s.visible_not_reported, s.visible / 50);
  }
}

// Twice the speeds, and the body turning about its own axis (markers rotate out of view
// and new ones in).
TEST(TrackingSequence, FasterMotionAndTurningFacesAreFollowed) {
  std::vector<test::AdaptorMotion> motions = test::cellMotions(0.04, 40 * kDeg);
  const SequenceStats s = runSequence(motions, 60, 300);
  report("fast 40 mm/s, 40 deg/s", s);
  // At these speeds a pentagonal adaptor can show only a marker at ~50 deg that is turning
  // into view and not yet detected: a frame or two without its pose.
  EXPECT_LE(s.lost_body_frames, 2);
  EXPECT_LT(s.max_rot, 2 * kDeg);
  EXPECT_LT(s.max_pos, 3e-3);
  EXPECT_LT(median(s.pos), 0.25e-3);
  EXPECT_LT(median(s.corner), 0.1);
  EXPECT_LE(s.visible_not_reported, s.visible / 20);
}

// The tracker's body poses through the double-rate filter: at the camera's capture times the
// filtered pose is within the raw bounds and never flips.
TEST(TrackingSequence, FilteredTrackerPosesFollowTheTruth) {
  const CameraModel cam = test::cellCamera();
  const sim::Renderer renderer(cam);
  const auto motions = test::cellMotions();
  MarkerTracker tracker(test::cellBodies(), cam);
  PoseKalmanFilter filter;
  std::vector<double> raw, filtered;
  for (int k = 0; k < 50; ++k) {
    const double t = k / 20.0;
    const sim::Frame frame = renderer.render(test::sceneAt(motions, t), geom::Pose::Identity(), 900 + k);
    const TrackerOutput out = tracker.update(frame.image, t);
    const TrackedBody* b = out.body("mandrel_adaptor");
    ASSERT_TRUE(b && b->pose.ok) << k;
    const UpdateResult r = filter.updateCaptured(b->pose.T_c_b, t);
    EXPECT_TRUE(r.status == UpdateStatus::Accepted || r.status == UpdateStatus::Initialised)
        << k << " " << toString(r.status) << " d2 " << r.mahalanobis2;
    const geom::Pose& truth = frame.bodies.front().T_c_body;
    raw.push_back(geom::poseError(b->pose.T_c_b, truth).translation);
    filtered.push_back(geom::poseError(filter.predict(t).T_c_b, truth).translation);
    EXPECT_LT(geom::poseError(filter.predict(t).T_c_b, truth).rotation, 1 * kDeg);
  }
  std::printf("mandrel adaptor: raw median %.3f mm, filtered median %.3f mm\n", median(raw) * 1e3,
              median(filtered) * 1e3);
  EXPECT_LT(median(filtered), 0.3e-3);
}

}  // namespace
}  // namespace stentsew::vision
