#include "exec/hand_eye_correction.hpp"

#include <algorithm>

namespace stentsew::exec {

bool HandEyeCorrection::addObservation(const geom::Pose& T_c_b_seen, const geom::Pose& T_r_ee,
                                       const geom::Pose& T_ee_b, const geom::Pose& T_b_x) {
  const geom::Pose T_c_b_model = T_c_r_ * T_r_ee * T_ee_b;
  if (gate_.min_samples > 0 && samples_ >= gate_.min_samples) {
    const geom::PoseError e = geom::poseError(T_c_b_seen * T_b_x, E_ * T_c_b_model * T_b_x);
    if (e.translation > gate_.position || e.rotation > gate_.rotation) {
      if (++rejected_ < gate_.max_rejections) return false;
      samples_ = 0;  // the gate opens: start again from this sample
    }
  }
  rejected_ = 0;
  const geom::Pose sample = T_c_b_seen * T_c_b_model.inverse();
  ++samples_;
  const double w = 1.0 / samples_;
  p_seen_mean_ += w * (T_c_b_seen.translation() - p_seen_mean_);
  p_model_mean_ += w * (T_c_b_model.translation() - p_model_mean_);
  const double gain = std::max(1.0 / samples_, min_gain_);
  E_ = samples_ == 1 ? sample : geom::interpolate(E_, sample, gain);
  const Eigen::Quaterniond q(sample.linear());
  R_mean_ = samples_ == 1 ? q : R_mean_.slerp(1.0 / samples_, q);
  return true;
}

geom::Pose HandEyeCorrection::rigidE() const {
  const Eigen::Matrix3d R = R_mean_.toRotationMatrix();
  return geom::makePose(R, p_seen_mean_ - R * p_model_mean_);
}

geom::Pose HandEyeCorrection::commandE() const {
  if (rigid_weight_ <= 0 || samples_ == 0) return E_;
  return geom::interpolate(E_, rigidE(), rigid_weight_);
}

geom::Pose HandEyeCorrection::flangeFor(const geom::Pose& T_c_x, const geom::Pose& T_ee_x) const {
  return (commandE() * T_c_r_).inverse() * T_c_x * T_ee_x.inverse();
}

geom::Pose HandEyeCorrection::predict(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const {
  return commandE() * T_c_r_ * T_r_ee * T_ee_x;
}

geom::Pose HandEyeCorrection::predictRigid(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const {
  return rigidE() * T_c_r_ * T_r_ee * T_ee_x;
}

Eigen::Matrix3d HandEyeCorrection::predictRotation(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const {
  return R_mean_.toRotationMatrix() * (T_c_r_ * T_r_ee * T_ee_x).linear();
}

Eigen::Vector3d HandEyeCorrection::predictPosition(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const {
  return rigidE() * (T_c_r_ * T_r_ee * T_ee_x).translation();
}

}  // namespace stentsew::exec
