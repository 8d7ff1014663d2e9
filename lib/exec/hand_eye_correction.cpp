#include "exec/hand_eye_correction.hpp"

#include <algorithm>

namespace stentsew::exec {

void HandEyeCorrection::Fit::add(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model, double min_gain,
                                 const CorrectionGate& gate) {
  const geom::Pose sample = T_c_b_seen * T_c_b_model.inverse();
  if (samples == 0) T_c_b_model_first = T_c_b_model;
  if (gate.switch_samples > 0) {
    const geom::PoseError d = geom::poseError(T_c_b_model, T_c_b_model_first);
    span = std::max({span, d.translation / gate.switch_motion, d.rotation / gate.switch_turn});
  }
  ++samples;
  const double w = 1.0 / samples;
  p_seen_mean += w * (T_c_b_seen.translation() - p_seen_mean);
  p_model_mean += w * (T_c_b_model.translation() - p_model_mean);
  E = samples == 1 ? sample : geom::interpolate(E, sample, std::max(w, min_gain));
  const Eigen::Quaterniond q(sample.linear());
  R_mean = samples == 1 ? q : R_mean.slerp(w, q);
}

bool HandEyeCorrection::Fit::admits(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model,
                                    const geom::Pose& T_b_x, const CorrectionGate& gate) const {
  const geom::PoseError e = geom::poseError(T_c_b_seen * T_b_x, E * T_c_b_model * T_b_x);
  return e.translation <= gate.position && e.rotation <= gate.rotation;
}

bool HandEyeCorrection::addObservation(const geom::Pose& T_c_b_seen, const geom::Pose& T_r_ee,
                                       const geom::Pose& T_ee_b, const geom::Pose& T_b_x) {
  const geom::Pose T_c_b_model = T_c_r_ * T_r_ee * T_ee_b;
  if (gate_.min_samples > 0 && fit_.samples >= gate_.min_samples &&
      !fit_.admits(T_c_b_seen, T_c_b_model, T_b_x, gate_)) {
    ++rejected_;
    if (challenge(T_c_b_seen, T_c_b_model, T_b_x)) return true;
    if (gate_.max_rejections <= 0 || rejected_ < gate_.max_rejections) return false;
    fit_ = {};  // the gate opens: start again from this sample
  }
  rejected_ = 0;
  challenger_ = {};
  fit_.add(T_c_b_seen, T_c_b_model, min_gain_, gate_);
  return true;
}

// A rejected view, for the challenger; true when the challenger, with it, took over.
bool HandEyeCorrection::challenge(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model,
                                  const geom::Pose& T_b_x) {
  if (gate_.switch_samples <= 0) return false;
  Challenger& ch = challenger_;
  if (ch.fit.samples > 0 && !ch.fit.admits(T_c_b_seen, T_c_b_model, T_b_x, gate_)) {
    if (++ch.misses < gate_.challenger_misses) return false;
    ch = {};
  }
  ch.misses = 0;
  ch.fit.add(T_c_b_seen, T_c_b_model, min_gain_, gate_);
  if (ch.fit.samples < gate_.switch_samples || ch.fit.span < std::max(1.0, fit_.span)) return false;
  fit_ = ch.fit;
  ch = {};
  rejected_ = 0;
  ++switches_;
  return true;
}

geom::Pose HandEyeCorrection::rigidE() const {
  const Eigen::Matrix3d R = fit_.R_mean.toRotationMatrix();
  return geom::makePose(R, fit_.p_seen_mean - R * fit_.p_model_mean);
}

geom::Pose HandEyeCorrection::commandE() const {
  if (rigid_weight_ <= 0 || fit_.samples == 0) return fit_.E;
  return geom::interpolate(fit_.E, rigidE(), rigid_weight_);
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
  return fit_.R_mean.toRotationMatrix() * (T_c_r_ * T_r_ee * T_ee_x).linear();
}

Eigen::Vector3d HandEyeCorrection::predictPosition(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const {
  return rigidE() * (T_c_r_ * T_r_ee * T_ee_x).translation();
}

}  // namespace stentsew::exec
