#pragma once
// What the executor sees: the cell's three marker bodies (the mandrel adaptor on C, the
// needle drivers' adaptors on A and B) tracked in every stereo frame, each through its own
// double-rate Kalman filter, and the needle in a driver's jaws on request.
//
// Per frame: KLT + forward-backward tracking of the markers in each image
// (vision/marker_tracker.hpp), the rigid-body pose from both images together
// (vision/stereo.hpp; mono when the right image is missing), then the body's Kalman filter
// updated at the frame's exposure time (vision/pose_filter.hpp), so poses at any later time
// are latency-compensated predictions. Frames: c = the left camera. Units: m, rad, s.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cell/camera_driver.hpp"
#include "cell/cell_config.hpp"
#include "vision/marker_body.hpp"
#include "vision/marker_tracker.hpp"
#include "vision/needle_detector.hpp"
#include "vision/pose_filter.hpp"

namespace stentsew::exec {

enum class Body { Mandrel = 0, DriverA = 1, DriverB = 2 };

struct CellVisionOptions {
  vision::MarkerTrackerOptions tracker;
  vision::PoseFilterOptions filter;
  vision::BodyPoseOptions body_pose;
  vision::NeedleDetectorOptions needle;
};

struct BodyObservation {
  bool found = false;            // a pose was estimated and the filter accepted it
  geom::Pose T_c_b = geom::Pose::Identity();  // the filtered pose at the exposure time
  geom::Pose T_c_b_frame = geom::Pose::Identity();  // this frame's own estimate (unfiltered)
  vision::UpdateStatus update = vision::UpdateStatus::Rejected;
  std::string message;
};

struct FrameObservation {
  double t_exposure = 0;
  long sequence = -1;
  std::array<BodyObservation, 3> bodies;  // by Body
};

class CellVision {
 public:
  CellVision(const cell::CellConfig& cell, vision::StereoCamera camera, CellVisionOptions options = {});

  FrameObservation process(const cell::StereoFrame& frame);
  // The filter's pose of a body at time t (prediction); nullopt unless it is tracking
  // (a measurement accepted within the filter's coast time).
  std::optional<geom::Pose> pose(Body b, double t) const;
  double lastSeen(Body b) const { return last_seen_[static_cast<int>(b)]; }
  void resetFilter(Body b) { filters_[static_cast<int>(b)].reset(); }

  // The needle in a driver's jaws in the newest processed frame, with the jaw pose from the
  // filtered adaptor pose at that frame's exposure. `needle` is the model to search with
  // (its grip_angle sets the nominal grip the offsets are relative to); `range`, when
  // given, replaces the options' search range.
  vision::NeedleDetection detectNeedle(Body driver, const vision::NeedleModel& needle, const vision::JawModel& jaws,
                                       const vision::NeedleSearchRange* range = nullptr) const;

  const vision::StereoCamera& camera() const { return camera_; }
  const std::vector<vision::MarkerBody>& bodies() const { return bodies_; }
  // The jaw frame d of driver A (0) or B (1) in its adaptor's frame.
  const geom::Pose& T_adaptor_d(int driver) const { return T_adaptor_d_[driver]; }

 private:
  vision::StereoCamera camera_;
  CellVisionOptions options_;
  std::vector<vision::MarkerBody> bodies_;
  std::array<geom::Pose, 2> T_adaptor_d_;
  std::unique_ptr<vision::MarkerTracker> left_, right_;
  std::array<vision::PoseKalmanFilter, 3> filters_;
  std::array<double, 3> last_seen_{-1e9, -1e9, -1e9};
  std::array<std::optional<geom::Pose>, 3> at_exposure_;
  cell::StereoFrame last_frame_;
  bool have_frame_ = false;
};

}  // namespace stentsew::exec
