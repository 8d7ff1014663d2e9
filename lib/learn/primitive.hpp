#pragma once
// A learned motion primitive (the paper's Section III-B, Table I) and the set of five that
// `stentsew learn` writes as `stentsew: primitives/1`. Plain data: no behaviour here.
//
// Coordinates. Primitive i moves `tool` and is expressed in `frame` (Table I, DESIGN.md:
// P1 needle in s0, P2 driver B in s0, P3 needle in s0, P4 driver A in n, P5 needle in n0),
// so every pose below is T_frame_tool, metres. The GMM and the GMR covariances use the
// 7-D point [t, x, y, z, rx, ry, rz]: t in seconds from the start of the primitive (the
// demonstrations' mean duration after DTW), (x, y, z) the tool origin in `frame`, and
// r = (rx, ry, rz) the rotation vector of the orientation relative to R_mean:
//     R_frame_tool = R_mean * exp([r]x)          (rad; never Euler angles)
#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "geom/pose.hpp"
#include "learn/gmm.hpp"

namespace stentsew::learn {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Primitive {
  int index = 0;               // 1..5, Table I
  std::string tool, frame;     // poses are T_frame_tool
  int trials = 0;              // demonstrations it was learned from

  // Model selection by k-fold cross-validation: the candidate K and the mean held-out
  // log-likelihood per sample (nats, in the units of the 7-D point above).
  int K = 0;
  std::vector<int> cv_ks;
  std::vector<double> cv_log_likelihood;

  Gmm gmm;                     // eq. 1-2, over [t, x, y, z, rx, ry, rz]
  Eigen::Matrix3d R_mean = Eigen::Matrix3d::Identity();  // Karcher mean orientation

  // Duration of the demonstrations (mean, s) and after the speed ratio (sum of dt * R).
  double duration_demo = 0, duration_scaled = 0;

  // GMR reference trajectory (eqs. 3-6) at the control steps t[k] in [0, duration_demo]:
  // mean pose T_frame_tool and the 6x6 covariance of [x, y, z, rx, ry, rz] (m, rad; r as
  // above, about R_mean). t_scaled[k] is the time of step k once R is applied:
  // t_scaled[k+1] = t_scaled[k] + (t[k+1] - t[k]) * speed_ratio[k].
  std::vector<double> t, t_scaled;
  std::vector<geom::Pose> mean;
  std::vector<Matrix6d> covariance;

  // Task context per step: spread of the aligned demonstrations about their mean
  // (translation, m RMS; rotation, deg RMS) and the speed ratio R (duration factor:
  // 2 = twice as slow as demonstrated, 0.5 = twice as fast).
  std::vector<double> translation_spread, rotation_spread_deg, speed_ratio;
};

// One demonstration of a primitive after DTW alignment, in the coordinates of the GMM:
// t (s, the primitive's mean time axis) and [x, y, z, rx, ry, rz] (m, rad about R_mean).
struct AlignedDemo {
  std::string trial;
  std::vector<double> t;
  std::vector<geom::Vector6d> x;
};

struct TrialSource {
  std::string file;    // as read (path relative to the demos folder)
  std::string sha256;  // of the file's bytes, lowercase hex
};

// The content of a primitives file: provenance plus the five primitives.
struct PrimitiveSet {
  std::string demos_dir;
  bool synthetic = false;               // the demonstrations came from the synthesiser
  std::vector<TrialSource> trials;      // trials used
  std::vector<std::string> excluded;    // trials skipped (--skip-bad-trials), with the reason
  unsigned seed = 1;
  // Every option of the run, flattened ("filter.cutoff_hz", "cv.k_max", ...), in SI units.
  std::vector<std::pair<std::string, double>> options;
  std::array<Primitive, 5> primitives;
};

}  // namespace stentsew::learn
