#include "exec/cell_vision.hpp"

#include "cell/marker_bodies.hpp"
#include "vision/stereo.hpp"

namespace stentsew::exec {

CellVision::CellVision(const cell::CellConfig& cell, vision::StereoCamera camera, CellVisionOptions options)
    : camera_(std::move(camera)),
      options_(std::move(options)),
      bodies_(cell::markerBodies(cell)),
      filters_{vision::PoseKalmanFilter(options_.filter), vision::PoseKalmanFilter(options_.filter),
               vision::PoseKalmanFilter(options_.filter)} {
  for (int d = 0; d < 2; ++d) T_adaptor_d_[d] = cell::T_adaptor_d(cell.needle_drivers[d]);
  left_ = std::make_unique<vision::MarkerTracker>(bodies_, camera_.left, options_.tracker);
  if (camera_.right.width > 0)
    right_ = std::make_unique<vision::MarkerTracker>(bodies_, camera_.right, options_.tracker);
}

FrameObservation CellVision::process(const cell::StereoFrame& frame) {
  FrameObservation out;
  out.t_exposure = frame.t_exposure;
  out.sequence = frame.sequence;
  const vision::TrackerOutput l = left_->update(frame.left, frame.t_exposure);
  std::optional<vision::TrackerOutput> r;
  if (right_ && !frame.right.empty()) r = right_->update(frame.right, frame.t_exposure);
  for (std::size_t b = 0; b < bodies_.size() && b < 3; ++b) {
    BodyObservation& o = out.bodies[b];
    vision::BodyPoseOptions bo = options_.body_pose;
    std::optional<geom::Pose> prior = pose(static_cast<Body>(b), frame.t_exposure);
    if (prior) bo.prior_T_c_b = &*prior;
    const vision::BodyPose p = r ? vision::estimateBodyPoseStereo(bodies_[b], l.observations, r->observations, camera_, bo)
                                 : vision::estimateBodyPose(bodies_[b], l.observations, camera_.left, bo);
    if (!p.ok) {
      o.message = p.message;
      at_exposure_[b].reset();
      continue;
    }
    const vision::UpdateResult u = filters_[b].updateCaptured(p.T_c_b, frame.t_exposure);
    o.update = u.status;
    if (u.status == vision::UpdateStatus::Rejected || u.status == vision::UpdateStatus::TooOld) {
      o.message = u.message;
      at_exposure_[b].reset();
      continue;
    }
    o.found = true;
    o.T_c_b_frame = p.T_c_b;
    o.T_c_b = filters_[b].predict(frame.t_exposure).T_c_b;
    at_exposure_[b] = o.T_c_b;
    last_seen_[b] = frame.t_exposure;
  }
  last_frame_ = frame;
  have_frame_ = true;
  return out;
}

std::optional<geom::Pose> CellVision::pose(Body b, double t) const {
  const vision::PoseKalmanFilter& f = filters_[static_cast<int>(b)];
  if (!f.initialised()) return std::nullopt;
  const vision::FilterState s = f.state(t);
  if (s != vision::FilterState::Tracking && s != vision::FilterState::Coasting) return std::nullopt;
  return f.predict(t).T_c_b;
}

vision::NeedleDetection CellVision::detectNeedle(Body driver, const vision::NeedleModel& needle,
                                                 const vision::JawModel& jaws,
                                                 const vision::NeedleSearchRange* range) const {
  vision::NeedleDetection none;
  const int b = static_cast<int>(driver);
  if (!have_frame_ || b == 0 || !at_exposure_[b]) {
    none.message = "the driver's adaptor is not seen in the newest frame";
    return none;
  }
  const geom::Pose T_c_d = *at_exposure_[b] * T_adaptor_d_[b - 1];
  std::vector<vision::NeedleView> views{{last_frame_.left, camera_.left, T_c_d}};
  if (!last_frame_.right.empty() && camera_.right.width > 0)
    views.push_back({last_frame_.right, camera_.right, camera_.T_l_r.inverse() * T_c_d});
  vision::NeedleDetectorOptions o = options_.needle;
  if (range) o.range = *range;
  return vision::detectNeedle(views, needle, jaws, o);
}

}  // namespace stentsew::exec
