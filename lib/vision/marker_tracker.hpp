#pragma once
// Continuous marker tracking: ArUco detection combined with a pyramidal Lucas-Kanade tracker
// with the forward-backward check (paper Section III-C, after Kalal et al. 2010).
//
// Per frame (update()):
//  1. One image pyramid (cv::buildOpticalFlowPyramid, with derivatives) for all markers.
//  2. Every marker tracked in the previous frame has its four corners q_i tracked forward
//     (previous -> current, q+_i) and backward (current -> previous, q-_i); a corner is an
//     inlier when both succeed and |q-_i - q_i| <= fb_threshold (tau = 1 px, the paper's).
//     A marker stays tracked with min_inlier_corners inliers (default all 4; with 3 the
//     fourth follows from the affine map of the other three).
//  3. The tracked corners are refined in the current image (MarkerDetector::refineMarker:
//     straight-line fits to the black border's edges), so tracking does not drift, and the
//     marker's bits are read back at the tracked corners and must decode to its own id in
//     its own orientation (a wrong track onto another marker or the background is dropped).
//  4. Re-detection with MarkerDetector: on the whole image on the first frame, every
//     redetect_every frames and whenever a body has no tracked marker (for its first
//     lost_patience frames without one, then every lost_redetect_every frames: a body out of
//     view, as a driver beyond one camera of a stereo pair, is not searched for in every
//     frame); otherwise in a region of interest around each marker of a body that is not
//     tracked but predicted visible (projected with the body's last pose). Detections start
//     tracks for markers that are not tracked; a scheduled re-detection also replaces
//     (re-anchors) the tracked ones.
//  5. Per body: when all its markers were tracked, LM from the last pose over their corners;
//     otherwise (or when a marker then reprojects badly) estimateBodyPose on its markers'
//     observations with the last pose as prior (which resolves IPPE's ambiguity without
//     flips); strongly foreshortened markers left out; the markers the estimator rejects
//     (inconsistent with the others) lose their track.
// Frames: c the camera, b a body (MarkerBody). Units: px, m, s.
#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "vision/camera_model.hpp"
#include "vision/marker_body.hpp"
#include "vision/marker_detector.hpp"
#include "vision/rigid_body_pose.hpp"

namespace stentsew::vision {

enum class TrackState {
  Detected,  // found by the detector in this frame
  Tracked,   // followed by KLT from the previous frame
  Lost,      // neither (see the reason)
};
const char* toString(TrackState s);

enum class LostReason {
  None,
  NotSeen,           // never detected yet / not detected in a re-detection
  ForwardBackward,   // fewer than min_inlier_corners corners passed the FB check
  LeftImage,         // a tracked corner too close to or outside the image border
  Degenerate,        // tracked quad not convex / too small
  IdMismatch,        // the bits at the tracked corners do not decode to the marker's id
  PoseOutlier,       // rejected by the rigid-body pose as inconsistent with the others
  BodyLost,          // the body's pose failed; all its tracks were dropped
};
const char* toString(LostReason r);

struct MarkerTrackerOptions {
  // Lucas-Kanade. Markers are ~40-50 px across at 0.45 m (f = 1000 px): a 15 x 15 window
  // covers a corner's two edges without reaching far past the marker's white quiet zone;
  // 3 pyramid levels (maxLevel 2) follow displacements up to ~30 px/frame (20 mm/s at 20 fps
  // is ~2 px/frame); faster motion is left to re-detection.
  int window = 15;        // px, odd
  int max_level = 2;
  int lk_iterations = 20;
  double lk_epsilon = 0.01;     // px
  double fb_threshold = 1.0;    // px, tau
  int min_inlier_corners = 4;   // 3 or 4
  double border_margin = 3;     // px: corners closer to the image border are lost
  double min_marker_side = 8;   // px: smaller tracked quads are degenerate
  // Step 3.
  bool refine_corners = true;
  bool verify_id = true;
  double max_id_bit_errors = 0.1;  // fraction of the marker's inner bits
  // Step 4.
  // A scheduled whole-image detection re-anchors the tracked markers and finds the markers
  // of a tracked body that its ROIs miss (a body moving fast, held by one oblique marker).
  // Every 20 frames: tracking_sequence_test's 40 mm/s, 40 deg/s sequence has the same worst
  // pose error with 20 as with 10 (1.39 mm, 0.89 deg), 3.5 mm / 3.5 deg without; the
  // detection every 10 frames was ~5 % of a simulated sewing run's CPU.
  int redetect_every = 20;      // frames; 0: only when needed
  // A body none of whose markers is tracked: the whole image every frame for its first
  // lost_patience frames without one (it just left view, or the camera resumed after a
  // transit), then every lost_redetect_every frames (0 or 1: every frame).
  int lost_patience = 10;       // frames
  int lost_redetect_every = 4;  // frames
  double roi_margin = 0.6;      // ROI = projected marker's box grown by this x its size
  int roi_min_padding = 12;     // px
  // A body's marker is predicted visible when its face normal makes an angle below this
  // with the direction to the camera and its projected corners are in the image.
  double max_view_angle = 75 * M_PI / 180;
  // Step 5. Markers seen at more than this angle between face normal and line of sight
  // (with the body's last pose) are left out of the pose while others are available: their
  // corners are the least accurate (~1 px at 70 deg) and cost millimetres in the pose.
  double max_pose_view_angle = 60 * M_PI / 180;
  // When all of a body's markers were tracked (none newly detected), refine its last pose
  // over their corners (LM) instead of the full IPPE hypothesis search; falls back to the
  // search when a marker reprojects worse than body_pose.max_reprojection_px.
  bool refine_from_last_pose = true;
  BodyPoseOptions body_pose;
  bool estimate_body_poses = true;
};

struct TrackedMarker {
  MarkerObservation observation;   // corners in px of this frame (valid unless Lost)
  std::string body;                // owning body's name ("" when not on a body)
  TrackState state = TrackState::Lost;
  LostReason reason = LostReason::NotSeen;
  int fb_inliers = 0;              // corners that passed the FB check (tracked markers)
  double fb_max_error = 0;         // px, max forward-backward error of its corners
  // Per corner |q-_i - q_i| (px); infinity where LK failed in either direction.
  std::array<double, 4> fb_errors{};
  int frames_tracked = 0;          // consecutive frames since its last detection
};

struct TrackedBody {
  std::string name;
  TrackState state = TrackState::Lost;  // Detected if any marker was detected, else Tracked
  std::string reason;                    // why Lost
  BodyPose pose;                         // estimateBodyPose's result (pose.ok)
};

struct TrackerOutput {
  double timestamp = 0;       // s, the frame's capture time
  long frame_index = 0;
  bool full_detection = false;  // the detector ran on the whole image
  int roi_detections = 0;       // detector runs on regions of interest
  // Markers detected or tracked in this frame (Lost ones are in `markers` only).
  std::vector<MarkerObservation> observations;
  std::vector<TrackedMarker> markers;  // every marker of every body, by id (foreign ids ignored)
  std::vector<TrackedBody> bodies;     // in the order of the tracker's bodies
  const TrackedMarker* marker(int id) const;
  const TrackedBody* body(const std::string& name) const;
};

class MarkerTracker {
 public:
  // All bodies use one dictionary (their MarkerBody::dictionary, which must agree); ids
  // must be unique across bodies (std::invalid_argument otherwise).
  MarkerTracker(std::vector<MarkerBody> bodies, CameraModel camera,
                MarkerTrackerOptions options = {}, MarkerDetectorOptions detector = {});

  // An 8-bit grey image of the camera's size (std::invalid_argument otherwise).
  TrackerOutput update(const cv::Mat& grey, double timestamp);
  void reset();  // forget all tracks (the next frame runs a full detection)

  const MarkerTrackerOptions& options() const { return options_; }
  const std::vector<MarkerBody>& bodies() const { return bodies_; }
  const MarkerDetector& detector() const { return detector_; }

 private:
  struct Track {
    MarkerObservation obs;
    int frames_tracked = 0;
  };
  std::vector<MarkerObservation> detectIn(const cv::Mat& grey, const cv::Rect& roi) const;
  bool verifyId(const cv::Mat& grey, const MarkerObservation& m) const;
  BodyPose refineFromPrior(const MarkerBody& body, const std::vector<MarkerObservation>& obs,
                           const geom::Pose& prior) const;

  std::vector<MarkerBody> bodies_;
  CameraModel camera_;
  MarkerTrackerOptions options_;
  MarkerDetector detector_;       // full images, with refinement
  MarkerDetector roi_detector_;   // regions of interest, refined afterwards in the full image
  std::map<int, int> body_of_id_; // marker id -> index in bodies_
  cv::Ptr<cv::aruco::Dictionary> dictionary_;

  std::vector<cv::Mat> prev_pyramid_;
  std::map<int, Track> tracks_;   // id -> current track
  std::vector<std::optional<geom::Pose>> last_pose_;
  std::vector<long> frames_untracked_;  // per body: consecutive frames without a tracked marker
  long frame_index_ = 0;
};

}  // namespace stentsew::vision
