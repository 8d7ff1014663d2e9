#pragma once
// Needle pose detection by the paper's constrained 2D/3D registration (Section III-C,
// Fig. 7): the needle is held by a driver whose jaw pose T_c_d is measured (from its
// marker body); its pose relative to the nominal grip is the 4-D NeedleOffset (tx along the
// jaws, rotations rx, ry, rz about d's axes, vision/needle_model.hpp). The offset is
// searched within NeedleSearchRange maximising the line-filter response
// (vision/line_filter.hpp) at the projected points of the needle model, summed over the
// cameras given (each point weighted by its share of the projected arc's length, so the
// sum approximates the response's line integral along the projected needle, of the
// response minus length_penalty, so neither compressing nor stretching the projected arc
// pays): a coarse grid on a blurred response, then NLopt (BOBYQA) refinement of
// the best grid poses on the sharp response.
//
// Scoring samples: the coarse grid uses the paper's 10 model points along the arc; the
// refinement uses `score_points` (default 30) evenly along the arc, which smooths the
// objective between pixels. Samples hidden by the jaws or the shaft (a ray-box /
// ray-cylinder test towards the camera centre in d, with a margin) contribute zero.
//
// Centreline fit (the reported pose): the filter response's ridge lies up to ~0.3 px off
// the wire's projected centreline (scale-space smoothing next to the jaws, the shaft and
// the wire's ends), which at ~18 px across the needle is several degrees. So from the
// refinement's best pose, a Gauss-Newton fit over the same 4 parameters minimises, in all
// views jointly, the distances along the projected arc's normal from centreline_points
// visible model samples to the wire's grey-level ridge: the image profile across the
// arc (Keys bicubic interpolation, every 0.25 px over +-(window + 1.25) px), detrended by
// the line through its outer 1 px each side; its maximum within +-window (a least-squares
// parabola over +-0.75 px), kept when its contrast over that baseline is at least
// centreline_min_contrast; Huber weights (centreline_huber). The window shrinks from
// centreline_window by 0.7 per iteration to centreline_window_min.
//
// "No needle": the evidence is taken at the refinement's best pose (objective, score,
// coverage, contrast) and from the centreline fit (ridge_contrast, the mean contrast of the
// ridge samples within centreline_huber of the fitted arc): found only when
// objective >= min_objective, score >= min_score, (score - background mean) >=
// min_contrast x background standard deviation, at least min_coverage of the arc is
// visible and ridge_contrast >= min_ridge_contrast. On rendered scenes with the default
// noise model (tests/support/needle_scenes.hpp) the objective alone overlaps (at least
// 0.109 with a needle over 192 images, up to 0.113 without over 120), the ridge contrast
// does not (at least 22.3 grey levels with a needle, at most 14.8 without): the wire's
// ridge stands out against the background's texture; min_objective is a floor below both.
// Units: m, rad, px; the response in [0, 1].
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "vision/camera_model.hpp"
#include "vision/line_filter.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::vision {

// One camera's view of the holding driver.
struct NeedleView {
  cv::Mat image;        // CV_8UC1 or CV_8UC3 (BGR), camera.width x camera.height
  CameraModel camera;
  geom::Pose T_c_d;     // the measured jaw frame in this camera
};

struct NeedleDetectorOptions {
  NeedleSearchRange range;
  LineFilterOptions filter;
  int model_points = 10;   // coarse grid samples along the arc (the paper's model)
  int score_points = 30;   // refinement samples along the arc
  // Coarse grid: number of values per dimension, evenly over [-range, range].
  int grid_tx = 9, grid_rx = 3, grid_ry = 9, grid_rz = 7;
  double length_penalty = 0.15;  // subtracted from the response along the arc (see above)
  int upsample = 2;          // the ROI is upsampled (bicubic) this much before filtering
  double coarse_blur = 1.5;  // px, Gaussian on the response for the grid
  double fine_blur = 0.5;    // px, Gaussian on the response for the refinement (0: none)
  int refine_starts = 4;     // best grid poses refined (at least 2 grid steps apart)
  int max_evaluations = 300; // per refinement
  // Centreline fit after the refinement (see above; 0 iterations: off, the refinement's
  // pose is reported and min_ridge_contrast is not applied).
  int centreline_iterations = 8;
  int centreline_points = 48;          // samples along the arc, per view
  double centreline_window = 3.0;      // px, +- along the normal at the first iteration
  double centreline_window_min = 1.5;  // px
  double centreline_min_contrast = 4;  // grey levels (2 sigma of the default noise)
  double centreline_huber = 0.5;       // px
  double centreline_damping = 1e-3;    // Levenberg damping, relative to the mean diagonal
  double occlusion_margin = 0.0002;  // m around the jaws and the shaft
  double jaw_gap = 0.0004;           // m, between the closed jaws (the wire)
  double shaft_length = 0.08;        // m behind the jaws
  double roi_margin = 4;             // px around the projected search envelope
  double min_objective = 0.09;       // the line integral per nominal arc length
  double min_score = 0.25;           // mean response along the visible arc
  double min_contrast = 1.5;         // (score - mean) / std of the ROI's response
  double min_coverage = 0.3;         // visible share of the projected arc
  double min_ridge_contrast = 18;    // grey levels, the centreline fit's ridge contrast
};

enum class NeedleStatus {
  Found,
  NoNeedle,   // the best pose's score is indistinguishable from the background
  NotInView,  // no camera sees the search region
};
const char* toString(NeedleStatus s);

struct NeedleDetection {
  NeedleStatus status = NeedleStatus::NotInView;
  std::string message;
  NeedleOffset offset;                     // of the reported pose (also when NoNeedle)
  geom::Pose T_d_n = geom::Pose::Identity();
  // At the refinement's best pose (before the centreline fit):
  double objective = 0;   // the maximised line integral, per projected nominal arc length
  double score = 0;       // mean response along the visible projected arc
  double coverage = 0;    // visible projected arc length / nominal projected arc length
  double background = 0;  // mean response in the regions of interest
  double contrast = 0;    // (score - background) / background standard deviation
  std::vector<cv::Rect> rois;  // per view (empty rect: view unused)
  int evaluations = 0;
  // The centreline fit at the reported pose: ridge samples within centreline_huber of the
  // projected arc (over the views), their share of the visible samples and their mean
  // contrast (grey levels over the profile's baseline); 0 when the fit is off.
  int ridge_samples = 0;
  double ridge_share = 0;
  double ridge_contrast = 0;
};

// Precondition: views non-empty; each image's size matches its camera (else
// std::invalid_argument); model/jaws as in needle_model.hpp.
NeedleDetection detectNeedle(const std::vector<NeedleView>& views, const NeedleModel& needle,
                             const JawModel& jaws, const NeedleDetectorOptions& options = {});

// The refinement's score (mean response at the score_points samples over the views) of
// one offset, as detectNeedle computes it: for diagnostics and tests.
double needleScore(const std::vector<NeedleView>& views, const NeedleModel& needle,
                   const JawModel& jaws, const NeedleOffset& offset,
                   const NeedleDetectorOptions& options = {});

// The centreline fit alone from `start` (the last stage of detectNeedle); `start` when no
// view is usable or too few ridge samples are found.
NeedleOffset fitNeedleCentreline(const std::vector<NeedleView>& views, const NeedleModel& needle,
                                 const JawModel& jaws, const NeedleOffset& start,
                                 const NeedleDetectorOptions& options = {});

// The region of interest of one view: the bounding box of the needle model projected over
// the search range's corners and centre, plus the margin, clipped to the image (empty
// when out of view).
cv::Rect needleSearchRoi(const CameraModel& camera, const geom::Pose& T_c_d,
                         const NeedleModel& needle, const NeedleSearchRange& range, double margin);

}  // namespace stentsew::vision
