#include "vision/marker_detector.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace stentsew::vision {
namespace {

const std::pair<const char*, int> kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

// Bilinear grey value at a pixel position (pixel centres at integers); false outside.
inline bool sample(const cv::Mat& img, double x, double y, double& value) {
  if (x < 0 || y < 0 || x > img.cols - 1.001 || y > img.rows - 1.001) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0) + x0;
  const uchar* r1 = img.ptr<uchar>(y0 + 1) + x0;
  value = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return true;
}

// A line a x + b y = c in normalised undistorted coordinates, (a, b) unit.
struct Line {
  Eigen::Vector2d n;
  double c = 0;
};

// Total least squares with one round of outlier rejection (residual > 3 robust sigma).
bool fitLine(std::vector<Eigen::Vector2d> pts, Line& line) {
  for (int round = 0; round < 2; ++round) {
    if (pts.size() < 3) return false;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) S += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
    line.n = es.eigenvectors().col(0);
    line.c = line.n.dot(mean);
    if (round == 1) break;
    std::vector<double> res;
    for (const auto& p : pts) res.push_back(std::abs(line.n.dot(p) - line.c));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(3 * 1.4826 * sorted[sorted.size() / 2], 1e-12);
    std::vector<Eigen::Vector2d> kept;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (res[i] <= limit) kept.push_back(pts[i]);
    if (kept.size() == pts.size()) break;
    pts = std::move(kept);
  }
  return true;
}

bool intersect(const Line& a, const Line& b, Eigen::Vector2d& x) {
  Eigen::Matrix2d A;
  A << a.n.transpose(), b.n.transpose();
  if (std::abs(A.determinant()) < 1e-6) return false;
  x = A.inverse() * Eigen::Vector2d(a.c, b.c);
  return true;
}

}  // namespace

int arucoDictionaryId(const std::string& name) {
  for (const auto& [n, id] : kDictionaries)
    if (name == n) return id;
  return -1;
}

MarkerDetector::MarkerDetector(const std::string& dictionary, const MarkerDetectorOptions& options,
                               const CameraModel* camera)
    : dictionary_(dictionary), options_(options) {
  const int id = arucoDictionaryId(dictionary);
  if (id < 0) throw std::invalid_argument("unknown ArUco dictionary '" + dictionary + "'");
  dict_ = cv::aruco::getPredefinedDictionary(id);
  params_ = cv::aruco::DetectorParameters::create();
  params_->adaptiveThreshWinSizeMin = options.adaptive_window_min;
  params_->adaptiveThreshWinSizeMax = options.adaptive_window_max;
  params_->adaptiveThreshWinSizeStep = options.adaptive_window_step;
  params_->adaptiveThreshConstant = options.adaptive_constant;
  params_->minMarkerPerimeterRate = options.min_perimeter_rate;
  params_->maxMarkerPerimeterRate = options.max_perimeter_rate;
  params_->polygonalApproxAccuracyRate = options.polygonal_approx_accuracy;
  params_->minCornerDistanceRate = options.min_corner_distance_rate;
  params_->minDistanceToBorder = options.min_distance_to_border;
  params_->maxErroneousBitsInBorderRate = options.max_erroneous_bits_rate;
  params_->errorCorrectionRate = options.error_correction_rate;
  params_->cornerRefinementMethod = options.refinement == CornerRefinement::Subpix
                                        ? cv::aruco::CORNER_REFINE_SUBPIX
                                        : cv::aruco::CORNER_REFINE_NONE;
  params_->cornerRefinementWinSize = 3;
  params_->cornerRefinementMinAccuracy = 0.01;
  if (camera) setCamera(*camera);
}

void MarkerDetector::setCamera(const CameraModel& camera) {
  camera_ = camera;
  has_camera_ = true;
}

std::vector<MarkerObservation> MarkerDetector::detect(const cv::Mat& grey) const {
  if (grey.empty() || grey.type() != CV_8UC1)
    throw std::invalid_argument("MarkerDetector::detect: needs a non-empty 8-bit grey image");
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, dict_, corners, ids, params_);
  std::vector<MarkerObservation> out(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out[i].id = ids[i];
    for (int k = 0; k < 4; ++k) out[i].corners[k] = Eigen::Vector2d(corners[i][k].x, corners[i][k].y);
  }
  if (options_.refinement == CornerRefinement::EdgeLines) {
    std::vector<MarkerObservation> kept;
    for (auto& m : out)
      if (refineMarker(grey, m) || !options_.drop_unrefined) kept.push_back(m);
    out = std::move(kept);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const MarkerObservation& a, const MarkerObservation& b) { return a.id < b.id; });
  return out;
}

void MarkerDetector::refineCorners(const cv::Mat& grey, std::vector<MarkerObservation>& markers) const {
  for (auto& m : markers) refineMarker(grey, m);
}

bool MarkerDetector::refineMarker(const cv::Mat& grey, MarkerObservation& marker) const {
  if (options_.refinement == CornerRefinement::None) return true;
  if (options_.refinement == CornerRefinement::Subpix) {
    std::vector<cv::Point2f> pts;
    for (const auto& c : marker.corners) pts.emplace_back(float(c.x()), float(c.y()));
    cv::cornerSubPix(grey, pts, cv::Size(3, 3), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 30, 0.01));
    for (int k = 0; k < 4; ++k) marker.corners[k] = Eigen::Vector2d(pts[k].x, pts[k].y);
    return true;
  }
  // Pixel <-> normalised undistorted coordinates (identity camera when none was given).
  const auto toNorm = [&](const Eigen::Vector2d& px) -> Eigen::Vector2d {
    return has_camera_ ? camera_.undistortPixel(px) : px;
  };
  const auto toPixel = [&](const Eigen::Vector2d& xn) -> Eigen::Vector2d {
    if (!has_camera_) return xn;
    return camera_.project(Eigen::Vector3d(xn.x(), xn.y(), 1));
  };
  const int bits = dict_->markerSize + 2;  // cells across the marker including the border
  std::array<Eigen::Vector2d, 4> corners = marker.corners;
  for (int iter = 0; iter < options_.edge_iterations; ++iter) {
    std::array<Eigen::Vector2d, 4> cn;
    for (int k = 0; k < 4; ++k) cn[k] = toNorm(corners[k]);
    const Eigen::Vector2d centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
    std::array<Line, 4> lines;  // edge k from corner k to corner k+1
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
      const double length = (b - a).norm();
      if (length < 4) return false;
      // Border width in px across this edge: the distance to the opposite edge / bits.
      const Eigen::Vector2d c = corners[(k + 2) % 4], d = corners[(k + 3) % 4];
      const Eigen::Vector2d dir = (b - a) / length;
      const Eigen::Vector2d nrm(-dir.y(), dir.x());
      const double across = std::abs(nrm.dot(0.5 * (c + d) - 0.5 * (a + b)));
      const double search = std::min(options_.edge_search_px, 0.45 * across / bits);
      if (search < options_.edge_min_search_px) return false;
      const double step = 0.25;
      const int ns = static_cast<int>(std::floor(search / step));
      const int count = std::max(4, static_cast<int>(length * (1 - 2 * options_.edge_corner_margin) /
                                                      options_.edge_sample_step));
      std::vector<Eigen::Vector2d> edge_pts;
      edge_pts.reserve(count);
      std::vector<double> profile(2 * ns + 1);
      for (int i = 0; i < count; ++i) {
        const double t = options_.edge_corner_margin +
                         (1 - 2 * options_.edge_corner_margin) * (i + 0.5) / count;
        // A point on the (curved, when distorted) edge and its local normal, pointing out.
        const Eigen::Vector2d q = toPixel((1 - t) * cn[k] + t * cn[(k + 1) % 4]);
        const Eigen::Vector2d q2 = toPixel((1 - t - 0.01) * cn[k] + (t + 0.01) * cn[(k + 1) % 4]);
        Eigen::Vector2d tan = (q2 - q).normalized();
        Eigen::Vector2d out(-tan.y(), tan.x());
        if (out.dot(q - centre) < 0) out = -out;
        bool inside = true;
        for (int s = -ns; s <= ns && inside; ++s) {
          const Eigen::Vector2d p = q + (s * step) * out;
          inside = sample(grey, p.x(), p.y(), profile[s + ns]);
        }
        if (!inside) continue;
        // Dark (border) inside, light (quiet zone) outside: the crossing of the mid level
        // is the edge (unbiased for a symmetric blur of a straight edge). The levels are the
        // extremes of the 3-tap smoothed profile, so a narrow quiet zone or the face beyond
        // it does not bias them.
        double dark = 1e9, light = -1e9;
        for (int s = 1; s < 2 * ns; ++s) {
          const double v = (profile[s - 1] + profile[s] + profile[s + 1]) / 3;
          dark = std::min(dark, v);
          light = std::max(light, v);
        }
        if (light - dark < options_.edge_min_contrast) continue;
        const double mid = 0.5 * (dark + light);
        // The dark-to-light crossing nearest the centre of the profile.
        double best = 1e9;
        for (int s = 0; s < 2 * ns; ++s) {
          const double v0 = profile[s], v1 = profile[s + 1];
          if (v0 > mid || v1 < mid || v0 == v1) continue;
          const double pos = (s + (mid - v0) / (v1 - v0) - ns) * step;
          if (std::abs(pos) < std::abs(best)) best = pos;
        }
        if (std::abs(best) > search) continue;
        edge_pts.push_back(toNorm(q + best * out));
      }
      if (static_cast<int>(edge_pts.size()) < std::max(4, count / 3)) return false;
      if (!fitLine(std::move(edge_pts), lines[k])) return false;
    }
    std::array<Eigen::Vector2d, 4> refined;
    for (int k = 0; k < 4; ++k) {
      // Corner k lies on edges k-1 and k.
      Eigen::Vector2d x;
      if (!intersect(lines[(k + 3) % 4], lines[k], x)) return false;
      refined[k] = toPixel(x);
      if ((refined[k] - marker.corners[k]).norm() > 3.0) return false;  // not the same corner
    }
    corners = refined;
  }
  marker.corners = corners;
  return true;
}

}  // namespace stentsew::vision
