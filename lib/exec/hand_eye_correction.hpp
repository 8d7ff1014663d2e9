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
// next sample (max_rejections 0: never). The gate judges with E itself.
//
// A held garbage view (an adaptor with a grazing face, for as long as the arm holds still)
// can also come first: E is then made of it and rejects the good views that follow. What
// tells the two apart is motion: a rigid base error predicts every pose the arm takes,
// while a garbage view belongs to one view. So the rejected views in a row are fitted as
// a challenger of their own (its first view, then its running mean, with the same gate;
// a view outside it is passed over, gate.challenger_misses in a row restart it); once it
// holds gate.switch_samples views over more of the arm's motion than E's own views (the
// span: the largest distance from the first view's pose in units of gate.switch_motion
// or gate.switch_turn, by the nominal kinematics; at least 1), it replaces E and the
// run's fit. A garbage view can also last while the arm moves (A's adaptor seen 2-4 mm
// off for 11 s of a grasp, design B, seed 7), but not over more motion than a run's
// cycles give E. gate.switch_samples 0: no challenger.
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
  int max_rejections = 20;      // 0: never reopens
  int switch_samples = 0;       // 0: no challenger
  double switch_motion = 0.02;  // m, of the body's origin (nominal kinematics)
  double switch_turn = 0.087;   // rad
  int challenger_misses = 10;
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
    fit_ = {};
    challenger_ = {};
    rejected_ = 0;
    switches_ = 0;
  }
  int rejectedInARow() const { return rejected_; }
  // How often a challenger took over (the views E had been made of were a held garbage view).
  int switches() const { return switches_; }

  int samples() const { return fit_.samples; }
  const geom::Pose& E() const { return fit_.E; }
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
  const Eigen::Quaterniond& meanRotation() const { return fit_.R_mean; }
  // x's orientation in c for a flange pose, with the mean rotation: R_c_x.
  Eigen::Matrix3d predictRotation(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;
  // x's origin in c for a flange pose, with the mean rotation and the translation fitted to
  // every accepted sample (the model's origin alone before the first).
  Eigen::Vector3d predictPosition(const geom::Pose& T_r_ee, const geom::Pose& T_ee_x) const;

 private:
  // E and the run's fit over a set of samples.
  struct Fit {
    geom::Pose E = geom::Pose::Identity();
    Eigen::Quaterniond R_mean = Eigen::Quaterniond::Identity();
    // Means of the samples' body origins, as seen and by the model (T_c_r T_r_ee T_ee_b).
    Eigen::Vector3d p_seen_mean = Eigen::Vector3d::Zero(), p_model_mean = Eigen::Vector3d::Zero();
    int samples = 0;
    geom::Pose T_c_b_model_first = geom::Pose::Identity();
    double span = 0;  // the largest motion from the first sample, in the gate's switch units
    void add(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model, double min_gain,
             const CorrectionGate& gate);
    bool admits(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model, const geom::Pose& T_b_x,
                const CorrectionGate& gate) const;
  };
  // The rejected views in a row, fitted on their own.
  struct Challenger {
    Fit fit;
    int misses = 0;
  };
  bool challenge(const geom::Pose& T_c_b_seen, const geom::Pose& T_c_b_model, const geom::Pose& T_b_x);

  geom::Pose T_c_r_ = geom::Pose::Identity();
  Fit fit_;
  Challenger challenger_;
  double min_gain_ = 0.2;
  CorrectionGate gate_;
  double rigid_weight_ = 0;
  int rejected_ = 0;
  int switches_ = 0;
};

}  // namespace stentsew::exec
