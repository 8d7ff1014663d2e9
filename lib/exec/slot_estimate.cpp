#include "exec/slot_estimate.hpp"

namespace stentsew::exec {

geom::Pose SlotEstimate::mandrel(geom::Pose T_c_a, const std::optional<geom::Pose>& T_r_ee,
                                 const HandEyeCorrection& corr) const {
  if (corr.samples() > 0 && T_r_ee) {
    if (options_.rotation_from_encoders) T_c_a.linear() = corr.predictRotation(*T_r_ee, T_ee_a_);
    const double w = options_.position_from_encoders;
    if (w > 0) T_c_a.translation() = (1 - w) * T_c_a.translation() + w * corr.predictPosition(*T_r_ee, T_ee_a_);
  }
  return T_c_a * T_a_m_;
}

void SlotEstimate::start(const geom::Pose& T_m_s, const geom::Pose& T_c_a, const std::optional<geom::Pose>& T_r_ee,
                         const HandEyeCorrection& corr) {
  T_m_s_ = T_m_s;
  T_c_m_ = mandrel(T_c_a, T_r_ee, corr);
  T_c_s_delivered_ = T_c_m_ * T_m_s_;
  frames_ = 0;
}

bool SlotEstimate::add(const geom::Pose& T_c_a, const std::optional<geom::Pose>& T_r_ee,
                       const HandEyeCorrection& corr) {
  if (frames_ < 0) return false;
  const geom::Pose T_c_m = mandrel(T_c_a, T_r_ee, corr);
  const geom::PoseError e = geom::poseError(T_c_m * T_m_s_, T_c_s_delivered_);
  if (e.translation > options_.gate_position || e.rotation > options_.gate_rotation) return false;
  ++frames_;
  T_c_m_ = frames_ == 1 ? T_c_m : geom::interpolate(T_c_m_, T_c_m, 1.0 / frames_);
  return true;
}

}  // namespace stentsew::exec
