#pragma once
// Hessian-based multi-scale line filter (Frangi et al. 1998, "Multiscale vessel enhancement
// filtering"), the curvilinear feature of the paper's needle detection (Section III-C).
//
// Per scale sigma (px) the image is smoothed with a Gaussian and its Hessian H (central
// differences) scaled by sigma^2; with the eigenvalues |l1| <= |l2|,
//   V = exp(-Rb^2 / (2 beta^2)) (1 - exp(-S^2 / (2 c^2))),  Rb = l1 / l2, S = |H|_F,
// and V = 0 where l2 has the wrong sign for the polarity (bright ridge: l2 < 0). The
// response is the maximum over scales, in [0, 1].
// Extension (edge suppression): next to a step edge the Hessian looks like a ridge's; a
// ridge's centre has no gradient, the flank of an edge a strong one. With G the
// sigma-normalised gradient magnitude (sigma |grad|), V is multiplied by
//   exp(-G^2 / (2 (gamma |l2|)^2)),  gamma = edge_suppression (0: off, plain Frangi). Units: px, grey levels (c is in grey
// levels of the sigma^2-normalised second derivatives).
#include <opencv2/core.hpp>
#include <vector>

namespace stentsew::vision {

enum class RidgePolarity { Bright, Dark, Both };

struct LineFilterOptions {
  // Scales matched to the needle's wire (0.4 mm at 0.45 m with f = 1000 px is ~0.9 px
  // wide; with the optics' blur its profile has a standard deviation of ~0.8 px).
  std::vector<double> scales{0.8, 1.2, 1.7};
  double beta = 0.5;  // blob vs line
  double c = 2.5;     // grey levels: structureness at which V reaches 1 - e^-1/2
  RidgePolarity polarity = RidgePolarity::Bright;
  double edge_suppression = 0.5;  // gamma above; 0 disables
};

// The filter response on `roi` of `image` (CV_8UC1, CV_8UC3 BGR or CV_32FC1; pixels around
// the ROI are used as context, the image border is replicated). Returns CV_32FC1 of
// roi.size(). Throws std::invalid_argument on an empty image, other types or a ROI outside
// the image, or no scales.
cv::Mat lineFilter(const cv::Mat& image, const cv::Rect& roi, const LineFilterOptions& options = {});

}  // namespace stentsew::vision
