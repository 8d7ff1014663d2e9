#pragma once
// ArUco marker detection tuned for the cell (markers of 20 mm at 0.45 m: ~40-50 px edges at
// f = 1000 px, on faces tilted up to ~70 deg; 640 x 480 grey images), followed by a
// sub-pixel corner refinement that fits straight lines to the four outer edges of the black
// border and intersects them. The edge fit is done in undistorted normalised coordinates,
// so it is exact under lens distortion; corners are returned as distorted pixels.
// Paper Section III-C (marker detection).
#include <Eigen/Core>
#include <array>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vision/camera_model.hpp"

namespace stentsew::vision {

struct MarkerObservation {
  int id = -1;
  // Pixels (distorted image), OpenCV order: the marker image's TL, TR, BR, BL corners of the
  // black border (= marker frame corners (-L/2, L/2), (L/2, L/2), (L/2, -L/2), (-L/2, -L/2)).
  std::array<Eigen::Vector2d, 4> corners;
};

// OpenCV's predefined dictionary id for a name such as "DICT_4X4_50"; -1 when unknown.
int arucoDictionaryId(const std::string& name);

enum class CornerRefinement {
  None,        // aruco's polygon corners (integer-ish, ~0.3-0.5 px)
  Subpix,      // aruco's CORNER_REFINE_SUBPIX (cv::cornerSubPix)
  EdgeLines,   // ours: least-squares lines through sub-pixel edge points, intersected
};

struct MarkerDetectorOptions {
  // cv::aruco::DetectorParameters for the cell. Adaptive threshold windows 5..25 px cover
  // the markers' border (a 4x4 marker of 40 px has 6.7 px bits) at every expected scale.
  int adaptive_window_min = 5, adaptive_window_max = 25, adaptive_window_step = 10;
  double adaptive_constant = 7;
  // Perimeter relative to the image's larger side: 0.08 * 640 = 51 px (a 13 px marker, far
  // smaller than any cell marker) .. 4 (whole image).
  double min_perimeter_rate = 0.08, max_perimeter_rate = 4.0;
  double polygonal_approx_accuracy = 0.05;
  double min_corner_distance_rate = 0.05;
  int min_distance_to_border = 2;  // px
  // Strongly foreshortened faces (>= 70 deg) give unreliable bits and poor corners.
  double max_erroneous_bits_rate = 0.35;
  double error_correction_rate = 0.6;

  CornerRefinement refinement = CornerRefinement::EdgeLines;
  // EdgeLines: edge samples every `edge_sample_step` px, skipping `edge_corner_margin` of
  // the edge's length at each end (the corners' neighbourhood is not a straight edge);
  // search +- `edge_search_px` along the edge normal for the gradient peak.
  double edge_sample_step = 1.0;
  double edge_corner_margin = 0.15;
  double edge_search_px = 2.5;
  int edge_iterations = 2;  // re-fit from the refined corners
  // A border narrower than edge_min_search_px / 0.45 px across (a face seen beyond ~70 deg
  // from frontal) cannot be located to sub-pixel accuracy: refinement fails.
  double edge_min_search_px = 1.0;
  double edge_min_contrast = 20;  // grey levels between border and quiet zone
  // detect(): drop markers whose refinement failed (their corners are ~1 px off and would
  // spoil the poses) instead of returning them unrefined.
  bool drop_unrefined = true;
};

class MarkerDetector {
 public:
  // `dictionary` an OpenCV predefined name (arucoDictionaryId >= 0, else std::invalid_argument).
  // `camera` is needed by EdgeLines refinement (straight lines in undistorted coordinates);
  // without it, the image is taken as undistorted.
  explicit MarkerDetector(const std::string& dictionary, const MarkerDetectorOptions& options = {},
                          const CameraModel* camera = nullptr);
  void setCamera(const CameraModel& camera);

  // 8-bit single-channel image. Markers sorted by id; duplicate ids are all returned.
  std::vector<MarkerObservation> detect(const cv::Mat& grey) const;
  // Refines corners in place per options.refinement (used by detect(), and by the tracker on
  // corners it has moved); observations whose refinement fails keep their input corners.
  void refineCorners(const cv::Mat& grey, std::vector<MarkerObservation>& markers) const;
  // One marker; false when the edges could not be fitted (corners unchanged).
  bool refineMarker(const cv::Mat& grey, MarkerObservation& marker) const;

  const MarkerDetectorOptions& options() const { return options_; }
  const std::string& dictionary() const { return dictionary_; }

 private:
  std::string dictionary_;
  MarkerDetectorOptions options_;
  CameraModel camera_;
  bool has_camera_ = false;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  cv::Ptr<cv::aruco::Dictionary> dict_;
};

}  // namespace stentsew::vision
