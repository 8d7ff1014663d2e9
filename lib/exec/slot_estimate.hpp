#pragma once
// The slot's pose in the camera over one stitch (what the slot-anchored primitives P1-P3
// are mapped through, eq. 9): measured at the delivery's end, then the mean of the frames
// whose slot lies within a gate of that first measurement (a view of the mandrel's adaptor
// partly hidden by the drivers is left out). Robot C holds still while a stitch is sewn and
// the per-frame errors of the adaptor's pose are independent, so the estimate improves
// during the stitch.
//
// Every measurement, the delivery's and each frame's, maps the adaptor's pose as seen to
// the mandrel the same way (mandrel()): the adaptor's position as seen (fused with the one
// C's encoders predict, SlotEstimateOptions::position_from_encoders), its orientation
// from C's encoders with the run's mean hand-eye rotation (HandEyeCorrection::
// predictRotation) when `rotation_from_encoders`, the correction has samples and the
// flange pose is known; else as seen. The adaptor's orientation as seen is off by ~0.1 deg
// for a whole view, up to ~1 deg in a poor one, which the ~0.1 m from the adaptor to the
// slot turn into 0.2-1.6 mm along the slot's normal, where the needle passes under the
// wire. A delivery measured with the orientation as seen and frames with the encoders'
// left every frame of such a view outside the gate, the slot at the delivery's error for
// the whole stitch (design D's slot 11 on seed 7: 1.56 mm, a 6.45 mm stitch).
// Frames: c camera, r C's nominal base, ee its flange, a the adaptor, m the mandrel, s the slot.
#include <algorithm>
#include <cmath>
#include <optional>

#include "exec/hand_eye_correction.hpp"
#include "geom/pose.hpp"

namespace stentsew::exec {

struct SlotEstimateOptions {
  double gate_position = 0.001;                 // m, a frame's slot from the delivery's
  double gate_rotation = 0.5 * M_PI / 180;      // rad
  bool rotation_from_encoders = true;
  // The adaptor's position: (1 - w) x as seen + w x from the encoders
  // (HandEyeCorrection::predictPosition), w this weight. A view's error along the slot's
  // normal is ~0.065 mm sd for a whole stitch (design A, seed 7, 18 stitches) and C's
  // unseen repeatability 0.058 mm per axis, so about half each; 0: as seen.
  double position_from_encoders = 0.5;
};

class SlotEstimate {
 public:
  SlotEstimate() = default;
  // T_ee_a: the adaptor on C's flange; T_ee_m: the mandrel frame on it.
  SlotEstimate(const geom::Pose& T_ee_a, const geom::Pose& T_ee_m, SlotEstimateOptions options = {})
      : T_ee_a_(T_ee_a), T_a_m_(T_ee_a.inverse() * T_ee_m), options_(options) {}

  // The mandrel frame from the adaptor seen at T_c_a while C's flange was at T_r_ee (nominal
  // FK of the joints measured then), `corr` C's hand-eye correction.
  geom::Pose mandrel(geom::Pose T_c_a, const std::optional<geom::Pose>& T_r_ee, const HandEyeCorrection& corr) const;

  // A stitch on slot T_m_s, from the adaptor seen at the delivery's end.
  void start(const geom::Pose& T_m_s, const geom::Pose& T_c_a, const std::optional<geom::Pose>& T_r_ee,
             const HandEyeCorrection& corr);
  // One frame's view of the adaptor; false when not measuring or outside the gate.
  bool add(const geom::Pose& T_c_a, const std::optional<geom::Pose>& T_r_ee, const HandEyeCorrection& corr);
  // Frames are ignored until the next start.
  void stop() { frames_ = -1; }

  bool measuring() const { return frames_ >= 0; }
  int frames() const { return std::max(frames_, 0); }  // in the mean (0: the delivery's alone)
  const geom::Pose& T_c_m() const { return T_c_m_; }
  geom::Pose T_c_s() const { return T_c_m_ * T_m_s_; }
  const geom::Pose& T_c_s_delivered() const { return T_c_s_delivered_; }

 private:
  geom::Pose T_ee_a_ = geom::Pose::Identity(), T_a_m_ = geom::Pose::Identity();
  SlotEstimateOptions options_;
  geom::Pose T_m_s_ = geom::Pose::Identity();
  geom::Pose T_c_m_ = geom::Pose::Identity();
  geom::Pose T_c_s_delivered_ = geom::Pose::Identity();
  int frames_ = -1;
};

}  // namespace stentsew::exec
