#pragma once
// Zero-phase Butterworth low-pass filtering of demonstrations (the paper's "low-pass
// filtering of the raw data", Section III-B).
//
// The filter is a digital Butterworth low-pass (bilinear transform with pre-warping,
// cascaded second-order sections) run forwards and then backwards (filtfilt): zero phase,
// squared magnitude response |H|^2 (so the effective -3 dB point is slightly below the
// cutoff: |H(f_c)|^2 = 1/2 means -6 dB at the cutoff). Edges: the signal is extended by
// odd reflection about its end points (3 * (2 * sections) samples, fewer for short signals)
// and each pass starts from the steady state of its first value, as scipy's filtfilt.
//
// Positions are filtered per coordinate. Orientations are filtered in the tangent space,
// never as quaternion components: (1) the rotation vectors of R_ref^T R_i, unwrapped along
// the sequence (across |w| = pi the equivalent vector w - 2 pi w/|w| nearest the previous
// one is taken), are filtered and mapped back with exp, R_ref being the middle of the path
// (the mean of its vectors unwrapped from the first sample); (2) the residuals
// log(Rbar_i^T R_i) relative to that result Rbar_i are filtered the same way and applied,
// R_i' = Rbar_i exp(residual_i), so a single chart's distortion far from R_ref cancels.
// Precondition: the unwrapped path stays within 2 pi of R_ref (less than a turn either way).
#include <Eigen/Core>
#include <vector>

#include "demo/demonstration.hpp"
#include "geom/pose.hpp"

namespace stentsew::demo {

struct FilterOptions {
  double cutoff_hz = 3.0;  // Hz, must be below the Nyquist frequency rate / 2
  int order = 2;           // 1..8
};

// Second-order sections [b0 b1 b2 1 a1 a2] (transposed direct form II).
struct Butterworth {
  std::vector<Eigen::Matrix<double, 6, 1>> sections;
};
// Throws std::invalid_argument for order out of 1..8 or cutoff not in (0, rate / 2).
Butterworth butterworthLowPass(int order, double cutoff_hz, double rate_hz);

// Forward-backward filtering of one signal. Signals of fewer than 2 samples are returned
// unchanged.
std::vector<double> filtfilt(const Butterworth& filter, const std::vector<double>& x);

// Positions and orientations of a pose sequence sampled at `rate_hz`.
std::vector<geom::Pose> lowPassPoses(const std::vector<geom::Pose>& poses, double rate_hz,
                                     const FilterOptions& options);

// All four pose streams of a trial; the sampling rate is taken from its mean time step
// (the recorder samples at the camera rate). Time stamps, jaws and holder are unchanged.
Trial lowPass(const Trial& trial, const FilterOptions& options);

}  // namespace stentsew::demo
