#pragma once
// The learning pipeline of `stentsew learn` (the paper's Section III-B): demonstrations of
// a stitch cycle -> the five motion primitives of Table I, each a GMM over
// [t, x, y, z, rx, ry, rz] with its GMR reference trajectory and speed ratio.
//
// Per trial: zero-phase low-pass filter (demo::lowPass), segmentation by the jaw events
// (demo::segmentTrial), each primitive in its reference frame (demo::expressInReferenceFrame).
// Per primitive:
//  1. DTW of all trials onto the medoid trial (demo::alignTrials); the common time axis is
//     the trials' mean timing: each reference sample at the mean over the trials of the
//     normalised time (in [0, 1]) DTW matches to it, times the mean duration (not the
//     medoid's own time stamps, which carry that one trial's time warp).
//  2. R_mean: the Karcher (geodesic L2) mean of every aligned orientation; the data point
//     of a sample is [t, p, log(R_mean^T R)] (s, m, rad): never Euler angles. Boundary
//     reflection: each trial's samples within 0.1 T of either end are added point-reflected
//     about that trial's end sample, so that the components at the ends regress through the
//     end poses (no overshoot of a decelerating end); the model's data then spans
//     [-0.1 T, 1.1 T], and GMR is evaluated on [0, T] only.
//  3. Feature scaling: each column is standardised (z = (x - mean) / std) for k-means++ and
//     EM, and the fitted model is mapped back exactly (mu = mean + S mu_z,
//     Sigma = S Sigma_z S, S = diag(std)); held-out log-likelihoods are converted likewise
//     (log p(x) = log p_z(z) - sum log std), so the file is in SI units.
//  4. K by k-fold cross-validation over [k_min, k_max] (selectComponentCount); the final
//     EM on all samples with that K from the time-sliced initialisation (K consecutive time
//     slices; Calinon 2007), the k-means++ refit only if that one degenerates.
//  5. GMR (eqs. 3-6) at N + 1 equally spaced steps t_k = k T / N over the mean duration T,
//     N = ceil(T * control_rate) (so steps are at most 1 / control_rate apart): mean pose
//     (p, R_mean exp(r)) and the 6x6 covariance of [p, r].
//  6. Task context: at each aligned sample the spread of the trials about their mean
//     (RMS distance in m; RMS angle to their Karcher mean in deg), interpolated linearly to
//     the control steps; R_k = speedRatio(spreads) (a duration factor: 2 = twice as slow);
//     t_scaled[k+1] = t_scaled[k] + (t[k+1] - t[k]) R_k.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "demo/demonstration.hpp"
#include "demo/dtw.hpp"
#include "demo/filter.hpp"
#include "demo/primitive_frames.hpp"
#include "demo/segmentation.hpp"
#include "learn/cross_validation.hpp"
#include "learn/gmr.hpp"
#include "learn/primitive.hpp"
#include "learn/speed_ratio.hpp"

namespace stentsew::learn {

struct LearnOptions {
  demo::FilterOptions filter;
  demo::SegmentationOptions segmentation;
  demo::DtwOptions dtw;
  CvOptions cv;            // cv.em.seed seeds the folds and k-means++
  GmrOptions gmr;
  double control_rate = 20;  // Hz
  SpeedRatioOptions speed;
};

// Every option as (name, value), SI units, for the primitives file.
std::vector<std::pair<std::string, double>> optionValues(const LearnOptions& options);

struct LearnResult {
  bool ok = false;
  std::string message;  // when !ok: which primitive could not be learned and why
  std::array<Primitive, 5> primitives;
  std::array<std::vector<AlignedDemo>, 5> demos;  // the aligned demonstrations (for plots)
  std::vector<std::string> notes;                 // EM / CV remarks (degenerate folds, ...)
};

// Preconditions: >= 2 trials that segment (as demo::readDemoSet checks); a trial that does
// not segment is an InputError naming its file and line.
LearnResult learnPrimitives(const demo::DemoSet& set, const LearnOptions& options);

// Steps 1-6 for one primitive from its trials in the reference frame (each >= 2 samples).
// ok = false (in `message`) when no K could be fitted.
struct PrimitiveFit {
  bool ok = false;
  std::string message;
  Primitive primitive;
  std::vector<AlignedDemo> demos;
  std::vector<std::string> notes;
};
PrimitiveFit learnPrimitive(int index, const std::vector<demo::PrimitiveSamples>& trials,
                            const LearnOptions& options);

// Karcher mean of rotations: R <- R exp(mean_i log(R^T R_i)) from the chordal mean until
// the step is below 1e-12 rad (at most 100 iterations). Precondition: non-empty, all within
// pi / 2 of each other for uniqueness.
Eigen::Matrix3d karcherMean(const std::vector<Eigen::Matrix3d>& rotations);

}  // namespace stentsew::learn
