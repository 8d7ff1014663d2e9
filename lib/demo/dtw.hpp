#pragma once
// Dynamic time warping of the trials of one primitive (the paper's Section III-B, after
// Berndt & Clifford 1994): multi-dimensional DTW on the features
//   [x, y, z, s * rx, s * ry, s * rz]
// per sample: the position (m) and the rotation vector (rad) of R_mean^T R relative to the
// mean orientation of all samples of all trials, scaled by s = rotation_scale (m per rad).
// Local cost: the Euclidean distance of the features; steps (1,0), (0,1), (1,1); the path is
// restricted to a Sakoe-Chiba band around the length-normalised diagonal:
// |i / (n - 1) - j / (m - 1)| <= max(band, 1 / (min(n, m) - 1)).
#include <Eigen/Core>
#include <cstddef>
#include <utility>
#include <vector>

#include "demo/primitive_frames.hpp"

namespace stentsew::demo {

struct DtwOptions {
  double band = 0.2;             // Sakoe-Chiba half-width, fraction of the normalised time
  double rotation_scale = 0.01;  // m per rad: 1 rad counts as 10 mm
};

struct DtwPath {
  double cost = 0;  // sum of local costs along the path
  std::vector<std::pair<std::size_t, std::size_t>> path;  // (i in a, j in b), (0,0) .. (n-1,m-1)
};

// Rows are samples, columns features. Preconditions: both non-empty, same column count.
DtwPath dtw(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const DtwOptions& options);

// The features above for one trial, relative to R_mean.
Eigen::MatrixXd dtwFeatures(const PrimitiveSamples& samples, const Eigen::Matrix3d& R_mean,
                            const DtwOptions& options);

struct Alignment {
  int reference = -1;        // index of the reference trial: the medoid of the DTW costs
  double mean_duration = 0;  // s, mean of the trials' durations
  // Every trial warped onto the reference's samples (the mean of the samples matched to
  // each reference sample: positions averaged, rotations by their chordal mean), all on
  // the common time axis: the reference's time stamps scaled to [0, mean_duration].
  std::vector<PrimitiveSamples> aligned;
  std::vector<double> cost;  // DTW cost of each trial against the reference (0 for itself)
};

// Precondition: >= 1 trial, all of the same primitive, each >= 2 samples.
Alignment alignTrials(const std::vector<PrimitiveSamples>& trials, const DtwOptions& options);

}  // namespace stentsew::demo
