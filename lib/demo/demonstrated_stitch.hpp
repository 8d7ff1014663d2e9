#pragma once
// The stitch a demonstration sewed: where the needle's tip went into the fabric and came
// out again on slot s0, and the stitch size between the two, measured as the simulator
// scores a sewn stitch (lib/sim/stitch_model.hpp: the tip's crossings of the fabric
// surface, the size their distance along the surface). This is the "demonstrated stitch
// size" the paper compares the sewn stitches with (Section IV, 4.10 mm there).
//
// Surface. The mandrel is a surface of revolution about z_m; near s0 it is taken as the
// cylinder about z_m through the slot's origin, radius R0 = |(T_m_s0.p)_xy|, the fabric
// lying on it: height h(p_m) = |p_xy| - R0, positive outside. Exact for a cylindrical
// section; on a taper of slope k the surface is off by k * dz (a 2 mm stitch half along
// the axis on a 5 % taper: 0.1 mm of height, ~0.15 mm of entry position).
// Distance along the surface between a and b: hypot(R0 * dtheta, dz), dtheta their angle
// about z_m (as FabricModel::surfaceDistance).
//
// Input: a trial's poses in the camera frame (demonstration.hpp) as recorded; the mandrel
// is static during a recording, so its mean pose over the trial is used. Do not low-pass
// them first: the learner's filter (demo/filter.hpp) biases the circle below by +0.04 mm
// of stitch and leaves it noisier (tests/demo/demonstrated_stitch_test.cpp).
// The stitch: the trial's longest run of samples with the tip under the surface whose
// deepest sample reaches `min_depth` (runs separated by fewer than `merge_gap` seconds
// above the surface are one: the tip resting on the fabric before it pierces flickers
// across it in the noise). Through the fabric a curved needle is turned about its centre,
// its tip following its own circle, so the entry and exit are where that circle crosses
// the surface: the circle of radius meta.needle.radius about the mean of the needle
// frame's origins, normal to the mean of its z axes, over the run; each crossing the one
// nearest the tip's own crossing (interpolated between the samples that straddle the
// surface). The mean over the run's ~40 samples takes most of the recording's per-sample
// noise out (0.2 mm per axis in the synthesiser, which moves the tip's own crossings by
// ~0.3 mm): 0.08 mm RMS per trial is left.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "demo/demonstration.hpp"

namespace stentsew::demo {

struct StitchMeasureOptions {
  double min_depth = 0.0002;  // m: a run under the surface counts when the tip gets this deep
  double merge_gap = 0.3;     // s
};

struct TrialStitch {
  std::string trial;      // the trial's file
  bool found = false;
  std::string message;    // why not found
  Eigen::Vector3d entry_s0 = Eigen::Vector3d::Zero(), exit_s0 = Eigen::Vector3d::Zero();  // m, in s0
  double t_entry = 0, t_exit = 0;  // s, on the trial's clock
  double depth = 0;       // m, deepest the tip went under the surface
  double size = 0;        // m, entry to exit along the surface
};

struct DemonstratedStitch {
  std::vector<TrialStitch> trials;
  int found = 0;                    // trials where the stitch was found
  double size_mean = 0, size_sd = 0;  // m, over those (sd 0 for fewer than 2)
};

// Preconditions: trial.size() >= 2 with its pose columns filled; meta.T_m_s0 off the
// mandrel axis (R0 > 0), else std::invalid_argument.
TrialStitch measureTrialStitch(const Trial& trial, const DemoMeta& meta,
                               const StitchMeasureOptions& options = {});

// Per trial (each as given: filter them first), and the mean and sd over those found.
DemonstratedStitch measureDemonstratedStitch(const std::vector<Trial>& trials, const DemoMeta& meta,
                                             const StitchMeasureOptions& options = {});

}  // namespace stentsew::demo
