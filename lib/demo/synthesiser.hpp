#pragma once
// A documented model of a human demonstrating one bimanual stitch cycle on slot s0, used
// to produce the shipped demonstration set (demos/, `stentsew synth-demos`). The output is
// SYNTHETIC and says so (DemoMeta::synthetic, generator).
//
// Geometry (slot frame s0: origin at the slot centre on the surface, z outward normal,
// x the stitch direction, y = z x x). The needle (vision::NeedleModel, radius r, half
// circle, frame n) pierces in the s0 x-z plane with z_n = -y_s0, its centre c = (0, 0, h)
// with h = sqrt(r^2 - (L/2)^2), so the tip enters the fabric at x = -L/2 and exits at
// x = +L/2 (L = stitch_length, 4.1 mm as in the paper). A point of the needle at arc angle
// phi lies at angle alpha + phi in the x-z plane about c, where alpha is the needle's
// rotation about z_n (alpha = 0: x_n = x_s0).
// Driver A holds the needle at the model's grip (T_d_n_nominal, plus a small per-trial
// NeedleOffset); driver B grips near the tip from the other side (the nominal grip at
// phi = arc - b_grip, turned by pi about y_d, so B's jaws point along +y_s0).
//
// The cycle (Table I; nominal durations in SynthOptions):
//   P1 A carries the needle from a start pose ~15 mm away (tip raised) to the entry pose
//      (tip touching the fabric at x = -L/2), pauses, then pierces: the needle turns about
//      its centre until its tip has emerged beyond the exit point (alpha_entry ->
//      alpha_grasp). B waits open near the exit and approaches the tip at the end.
//   P2 B closes on the tip; both hold; the needle turns a little further.
//   P3 A opens and backs off; B turns the needle along its arc until the swage has left
//      the fabric, then lifts it to a hand-over pose above the slot; A approaches it.
//   P4 A closes on the needle held by B; A's grip settles onto its final grip (T_n_dA).
//   P5 B opens and backs off; A brings the needle back to the start pose of the cycle.
// Per trial: each primitive's duration is scaled by a factor in [1 - duration_spread,
// 1 + duration_spread] and its phase is warped monotonically (s + e sin(2 pi s) / (2 pi),
// |e| <= time_warp); poses far from the fabric are displaced by a random rigid offset
// (far_position / far_rotation standard deviations per axis) that fades to zero as the
// needle reaches the fabric and grows again as it leaves; while in contact only a small
// offset of the whole stitch (contact_position / contact_rotation) remains. Measurement
// noise (position_noise, rotation_noise: per-axis standard deviations, independent per
// pose and sample, the vision module's level) is added to every recorded pose; jaw
// glitches are 1-2 sample flips (shorter than the segmenter's debounce) away from, and
// bounces right after, the true jaw events (drawn from their own random stream, so the
// poses do not depend on jaw_glitches). The holder column is the true holder.
#include <array>
#include <utility>

#include "demo/demonstration.hpp"
#include "demo/primitive_frames.hpp"

namespace stentsew::demo {

struct SynthOptions {
  int trials = 5;
  unsigned seed = 1;
  double position_noise = 0.0002;  // m, per axis
  double rotation_noise = 0.003;   // rad, per axis
  bool jaw_glitches = true;
  double stitch_length = 0.0041;   // m, entry to exit along x_s0
  std::array<double, 5> durations{4.5, 0.8, 3.0, 1.0, 3.0};  // s, nominal per primitive
  double duration_spread = 0.15;   // relative
  double time_warp = 0.3;          // phase warp amplitude e (< 1 keeps it monotone)
  double far_position = 0.003;     // m, per axis
  double far_rotation = 0.10;      // rad, per axis
  double contact_position = 0.00005; // m, per axis
  double contact_rotation = 0.002;   // rad, per axis
};

struct SynthResult {
  DemoSet set;
  // Noise-free nominal paths (no per-trial variation) of each primitive in its reference
  // frame, at the recording rate with the nominal durations.
  std::array<PrimitiveSamples, 5> nominal;
  // The piercing part of P1 (from the tip touching the fabric until the tip has emerged),
  // in P1's nominal time, s.
  std::pair<double, double> piercing{0, 0};
};

// meta supplies rate, camera, T_m_s0 and the needle; T_c_m0 is the (static) mandrel pose
// in the camera frame. Deterministic for a given seed.
SynthResult synthesiseDemos(const SynthOptions& options, const DemoMeta& meta,
                            const geom::Pose& T_c_m0);

}  // namespace stentsew::demo
