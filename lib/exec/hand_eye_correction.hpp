#pragma once
// The residual hand-eye error of one arm as the camera sees it, and the look-and-move step
// that removes it (the paper's eqs. 8 and 10).
//
// The cell file puts the arm's base at T_c_r = inverse(T_w_c) * T_w_base in the camera; the
// true base differs by the hand-eye calibration error, so a body b rigid on the flange
// (T_ee_b) is seen at
//   T_c_b_seen = E * T_c_r * T_r_ee(q) * T_ee_b,
// with E (a pose in c) constant for a rigid base error. Every camera frame in which the
// body is found gives a sample E_k = T_c_b_seen(t_e) * inverse(T_c_r * T_r_ee(q(t_e)) * T_ee_b),
// with q taken at the frame's exposure time t_e (the latency compensation); E is their
// running mean (gain 1/n, never below min_gain, so a changing error is followed).
// Commanding a frame x rigid on the flange (T_ee_x) to T_c_x* then means commanding
//   T_r_ee* = inverse(E * T_c_r) * T_c_x* * inverse(T_ee_x),
// i.e. the error between where x is seen and where it must be, mapped to the flange and
// applied at the camera rate. Frames: c camera, r the arm's nominal base, ee flange.
//
// Outliers: once `gate.min_samples` samples are in, a view in which a frame x rigid on the
// body (T_b_x: the tool, where the error matters; the body itself by default) lies farther
// than gate.position / gate.rotation from where E predicts it (a pose from a partly hidden
// or grazing adaptor) is left out; after gate.max_rejections consecutive rejections the gate
// opens (the error really changed, e.g. the arm was re-registered) and E restarts from the
// next sample. The gate judges with E itself.
//
// The rotation of a rigid base error does not change from pose to pose (an arm's
// repeatability displaces its flange, it does not turn it), whereas what the camera sees of
// a body's orientation is off by an error that depends on the view (~0.1 deg for the
// mandrel's adaptor, the same for every frame of a pose). E follows the view of the last
// ~1 / min_gain frames; meanRotation() is the mean of every accepted sample's rotation
// since the start (or since the gate last opened), which averages the views' errors over
// all the poses seen. predictRotation() puts a body's orientation in c from the encoders
// with it; predictPosition() a point's position, with the translation that fits every
// accepted sample with that rotation: t = mean(p_seen) - R_mean mean(p_model) over the
// body's positions (a rigid E moves every point as p -> R p + t), so the error of each view
// counts in the proportion of the run's frames taken from it, and what remains is the
// arm's repeatability, which the encoders do not see.
#include <Eigen/Geometry>

#include "geom/pose.hpp"

namespace stentsew::exec {

struct CorrectionGate {
  int min_samples = 0;          // 0: no gate
  double position = 0.002;      // m, at the body
  double rotation = 0.0175;     // rad
  int max_rejections = 20;
};

class HandEyeCorrection {
 public:
  HandEyeCorrection() = default;
  // rigid_weight in [0, 1]: what the arm is commanded and predicted with (flangeFor,
  // predict) is E interpolated this far towards rigidE(); 0: E.
  HandEyeCorrection(const geom::Pose& T_c_r_nominal, double min_gain, CorrectionGate gate = {},
                    double rigid_weight = 0.0)
      : T_c_r_(T_c_r_nominal), min_gain_(min_gain), gate_(gate), rigid_weight_(rigid_weight) {}

  // One observation: the body seen at T_c_b_seen while the flange was at T_r_ee (nominal
  // FK of the measured joints at the exposure time). False when the gate left it out.
  bool addObservation(const geom::Pose& T_c_b_seen, const geom::Pose& T_r_ee, const geom::Pose& T_ee_b,
                      const geom::Pose& T_b_x = geom::Pose::Identity());
  void reset() {
    E_ = geom::Pose::Identity();
    R_mean_ = Eigen::Quaterniond::Identity();
    p_seen_mean_ = p_model_mean_ = Eigen::Vector3d::Zero();
    samples_ = 0;
    rejected_ = 0;
  }
  int rejectedInARow() const { return rejected_; }

  int samples() const { return samples_; }
  const geom::Pose& E() const { return E_; }
  // The rigid error fitted to every accepted sample: the mean rotation and the translation
  // of predictPosition (identity before the first sample).
  geom::Pose rigidE() const;
  // What flangeFor and predict use: E, or E towards rigidE() by rigid_weight.
  geom::Pose commandE() const;
  // The flange pose in r that puts x (T_ee_x on the flange) at T_c_x in the camera.
  geom::Pose flangeFor(const geom::Pose& T_c_x, const geom::Pose& T_ee_x) const;
  // Where x is predicted in the camera for a flange pose (the model with the correction).
  geom::Pose predict(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;
  // The same with rigidE() alone.
  geom::Pose predictRigid(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;
  double rigidWeight() const { return rigid_weight_; }
  // The mean rotation of E over every accepted sample (identity before the first).
  const Eigen::Quaterniond& meanRotation() const { return R_mean_; }
  // x's orientation in c for a flange pose, with the mean rotation: R_c_x.
  Eigen::Matrix3d predictRotation(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;
  // x's origin in c for a flange pose, with the mean rotation and the translation fitted to
  // every accepted sample (the model's origin alone before the first).
  Eigen::Vector3d predictPosition(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;

 private:
  geom::Pose T_c_r_ = geom::Pose::Identity();
  geom::Pose E_ = geom::Pose::Identity();
  Eigen::Quaterniond R_mean_ = Eigen::Quaterniond::Identity();
  // Means of the accepted samples' body origins, as seen and by the model (T_c_r T_r_ee T_ee_b).
  Eigen::Vector3d p_seen_mean_ = Eigen::Vector3d::Zero(), p_model_mean_ = Eigen::Vector3d::Zero();
  double min_gain_ = 0.2;
  CorrectionGate gate_;
  double rigid_weight_ = 0;
  int samples_ = 0;
  int rejected_ = 0;
};

}  // namespace stentsew::exec
