#include "vision/needle_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlopt.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

namespace stentsew::vision {

using Eigen::Vector2d;
using Eigen::Vector3d;

const char* toString(NeedleStatus s) {
  switch (s) {
    case NeedleStatus::Found: return "found";
    case NeedleStatus::NoNeedle: return "no needle";
    case NeedleStatus::NotInView: return "not in view";
  }
  return "?";
}

cv::Rect needleSearchRoi(const CameraModel& camera, const geom::Pose& T_c_d,
                         const NeedleModel& needle, const NeedleSearchRange& range, double margin) {
  const std::vector<Vector3d> pts = needle.arcPoints(16);
  double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c)
        for (int d = -1; d <= 1; ++d) {
          const geom::Pose T_c_n =
              T_c_d * T_d_n(needle, range.at(a, b, c, d));
          for (const Vector3d& p : pts) {
            const Vector3d q = T_c_n * p;
            if (q.z() <= 1e-3) return {};
            const Vector2d px = camera.project(q);
            umin = std::min(umin, px.x());
            umax = std::max(umax, px.x());
            vmin = std::min(vmin, px.y());
            vmax = std::max(vmax, px.y());
          }
        }
  const cv::Rect box(static_cast<int>(std::floor(umin - margin)), static_cast<int>(std::floor(vmin - margin)),
                     static_cast<int>(std::ceil(umax - umin + 2 * margin)) + 1,
                     static_cast<int>(std::ceil(vmax - vmin + 2 * margin)) + 1);
  return box & cv::Rect(0, 0, camera.width, camera.height);
}

namespace {

struct ViewData {
  const NeedleView* view = nullptr;
  cv::Rect roi;
  cv::Mat coarse, fine;  // blurred responses on the ROI
  cv::Mat grey;          // CV_32FC1 image crop: the ROI and a border, for the centreline fit
  cv::Point grey_origin; // its top-left pixel in the image
  Vector3d camera_in_d;
  double mean = 0, stddev = 0;
  double nominal_length = 0;  // px, the projected arc at the nominal grip
  int up = 1;                 // response map pixels per image pixel
  // Image pixel -> response map coordinates.
  double mapX(double u) const { return (u - roi.x + 0.5) * up - 0.5; }
  double mapY(double v) const { return (v - roi.y + 0.5) * up - 0.5; }
};

// The driver's solid parts in d: both jaws as one box (the gap between them is hidden too)
// and the shaft as a cylinder along -x_d.
struct DriverSolid {
  Vector3d lo, hi;
  double shaft_x0 = 0, shaft_x1 = 0, shaft_r2 = 0;

  // The segment from p towards the camera centre e crosses (or p lies in) the solid.
  bool hides(const Vector3d& p, const Vector3d& e) const {
    const Vector3d dir = e - p;
    double t0 = 0, t1 = 1;
    bool box = true;
    for (int k = 0; k < 3 && box; ++k) {
      if (std::abs(dir[k]) < 1e-15) {
        if (p[k] < lo[k] || p[k] > hi[k]) box = false;
        continue;
      }
      double a = (lo[k] - p[k]) / dir[k], b = (hi[k] - p[k]) / dir[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) box = false;
    }
    if (box) return true;
    // Cylinder y^2 + z^2 <= r^2, x in [x1, x0] (x1 < x0 <= 0).
    const double A = dir.y() * dir.y() + dir.z() * dir.z();
    const double B = 2 * (p.y() * dir.y() + p.z() * dir.z());
    const double C = p.y() * p.y() + p.z() * p.z() - shaft_r2;
    double s0, s1;
    if (A < 1e-18) {
      if (C > 0) return false;
      s0 = 0;
      s1 = 1;
    } else {
      const double disc = B * B - 4 * A * C;
      if (disc < 0) return false;
      const double sq = std::sqrt(disc);
      s0 = std::max(0.0, (-B - sq) / (2 * A));
      s1 = std::min(1.0, (-B + sq) / (2 * A));
      if (s0 > s1) return false;
    }
    // The x range along [s0, s1] must meet [x1, x0].
    const double xa = p.x() + s0 * dir.x(), xb = p.x() + s1 * dir.x();
    return std::max(xa, xb) >= shaft_x1 && std::min(xa, xb) <= shaft_x0;
  }
};

double bilinear(const cv::Mat& m, double x, double y) {
  if (!(x >= 0 && y >= 0 && x <= m.cols - 1 && y <= m.rows - 1)) return 0;
  const int ix = std::min(static_cast<int>(x), m.cols - 2), iy = std::min(static_cast<int>(y), m.rows - 2);
  const double fx = x - ix, fy = y - iy;
  const float* r0 = m.ptr<float>(iy);
  const float* r1 = m.ptr<float>(iy + 1);
  return (1 - fy) * ((1 - fx) * r0[ix] + fx * r0[ix + 1]) + fy * ((1 - fx) * r1[ix] + fx * r1[ix + 1]);
}

// Keys' cubic convolution (a = -0.5) of a CV_32FC1 map at (x, y); 0 outside.
double bicubic(const cv::Mat& m, double x, double y) {
  if (!(x >= 1 && y >= 1 && x <= m.cols - 3 && y <= m.rows - 3)) return bilinear(m, x, y);
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const auto weights = [](double t, double* w) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = -0.5 * t3 + t2 - 0.5 * t;
    w[1] = 1.5 * t3 - 2.5 * t2 + 1;
    w[2] = -1.5 * t3 + 2 * t2 + 0.5 * t;
    w[3] = 0.5 * t3 - 0.5 * t2;
  };
  double wx[4], wy[4];
  weights(x - ix, wx);
  weights(y - iy, wy);
  double sum = 0;
  for (int j = 0; j < 4; ++j) {
    const float* row = m.ptr<float>(iy - 1 + j) + ix - 1;
    sum += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
  }
  return sum;
}

struct Scorer {
  const std::vector<ViewData>& views;
  const NeedleModel& needle;
  const DriverSolid& solid;
  geom::Pose nominal;
  double penalty = 0;
  int evaluations = 0;
  double visible_length = 0, response_length = 0;  // of the last evaluation, px

  // The line integral of the response along the visible part of the projected arc
  // (samples weighted by their share of the projected curve's length), summed over the
  // views and divided by the projected length of the nominal needle: a compressed
  // projection cannot stack samples on the brightest spot. The response is reduced by
  // `penalty` so that stretching the projection off the ridge costs.
  double operator()(const NeedleOffset& o, const std::vector<Vector3d>& pts_n, bool coarse) {
    ++evaluations;
    const geom::Pose T_d_n = offsetPose(o) * nominal;
    double sum = 0, norm = 0;
    visible_length = response_length = 0;
    const std::size_t n = pts_n.size();
    std::vector<Vector2d> px(n);
    std::vector<char> vis(n);
    for (const ViewData& v : views) {
      const geom::Pose T_c_n = v.view->T_c_d * T_d_n;
      const cv::Mat& map = coarse ? v.coarse : v.fine;
      for (std::size_t i = 0; i < n; ++i) {
        const Vector3d p_c = T_c_n * pts_n[i];
        vis[i] = p_c.z() > 1e-3 && !solid.hides(T_d_n * pts_n[i], v.camera_in_d);
        px[i] = p_c.z() > 1e-3 ? v.view->camera.project(p_c) : Vector2d::Zero();
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (!vis[i]) continue;
        double w = 0;
        if (i > 0) w += 0.5 * (px[i] - px[i - 1]).norm();
        if (i + 1 < n) w += 0.5 * (px[i + 1] - px[i]).norm();
        const double r = bilinear(map, v.mapX(px[i].x()), v.mapY(px[i].y()));
        sum += w * (r - penalty);
        response_length += w * r;
        visible_length += w;
      }
      norm += v.nominal_length;
    }
    return sum / std::max(1e-9, norm);
  }
};

struct RefineData {
  Scorer* scorer;
  const std::vector<Vector3d>* pts;
  const NeedleSearchRange* range;
};

NeedleOffset fromUnit(const double* x, const NeedleSearchRange& r) {
  return r.at(x[0], x[1], x[2], x[3]);
}

double refineObjective(unsigned, const double* x, double*, void* data) {
  auto* d = static_cast<RefineData*>(data);
  return (*d->scorer)(fromUnit(x, *d->range), *d->pts, false);
}

// Regions of interest, filter responses and background statistics of the usable views.
std::vector<ViewData> prepareViews(const std::vector<NeedleView>& views, const NeedleModel& needle,
                                   const NeedleDetectorOptions& opt, std::vector<cv::Rect>& rois) {
  if (views.empty()) throw std::invalid_argument("detectNeedle: no views");
  std::vector<ViewData> used;
  used.reserve(views.size());
  for (const NeedleView& v : views) {
    if (v.image.empty() || v.image.cols != v.camera.width || v.image.rows != v.camera.height)
      throw std::invalid_argument("detectNeedle: image size does not match the camera");
    ViewData d;
    d.view = &v;
    d.roi = needleSearchRoi(v.camera, v.T_c_d, needle, opt.range, opt.roi_margin);
    rois.push_back(d.roi);
    if (d.roi.width < 8 || d.roi.height < 8) continue;
    cv::Mat response;
    const int up = std::max(1, opt.upsample);
    if (up == 1) {
      response = lineFilter(v.image, d.roi, opt.filter);
    } else {
      // The ROI with context, upsampled (bicubic), filtered at scales in upsampled pixels.
      const int border = 8;
      const cv::Rect crop = cv::Rect(d.roi.x - border, d.roi.y - border, d.roi.width + 2 * border,
                                     d.roi.height + 2 * border) &
                            cv::Rect(0, 0, v.image.cols, v.image.rows);
      cv::Mat grey = v.image(crop), big;
      if (grey.type() == CV_8UC3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
      cv::resize(grey, big, cv::Size(), up, up, cv::INTER_CUBIC);
      LineFilterOptions f = opt.filter;
      for (double& s : f.scales) s *= up;
      response = lineFilter(big, cv::Rect((d.roi.x - crop.x) * up, (d.roi.y - crop.y) * up,
                                          d.roi.width * up, d.roi.height * up), f);
    }
    d.up = up;
    {
      const int border = 8;
      const cv::Rect crop = cv::Rect(d.roi.x - border, d.roi.y - border, d.roi.width + 2 * border,
                                     d.roi.height + 2 * border) &
                            cv::Rect(0, 0, v.image.cols, v.image.rows);
      cv::Mat g = v.image(crop);
      if (g.type() == CV_8UC3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
      g.convertTo(d.grey, CV_32F);
      d.grey_origin = crop.tl();
    }
    cv::GaussianBlur(response, d.coarse, cv::Size(0, 0), opt.coarse_blur * up);
    if (opt.fine_blur > 0)
      cv::GaussianBlur(response, d.fine, cv::Size(0, 0), opt.fine_blur * up);
    else
      d.fine = response;
    cv::Scalar mean, stddev;
    cv::meanStdDev(d.fine, mean, stddev);
    d.mean = mean[0];
    d.stddev = stddev[0];
    d.camera_in_d = v.T_c_d.inverse().translation();
    {
      const std::vector<Vector3d> pts = needle.arcPoints(std::max(2, opt.score_points));
      const geom::Pose T_c_n = v.T_c_d * needle.T_d_n_nominal();
      for (std::size_t i = 1; i < pts.size(); ++i)
        d.nominal_length += (v.camera.project(T_c_n * pts[i]) - v.camera.project(T_c_n * pts[i - 1])).norm();
    }
    used.push_back(std::move(d));
  }
  return used;
}

DriverSolid driverSolid(const JawModel& jaws, const NeedleDetectorOptions& opt) {
  DriverSolid solid;
  const double m = opt.occlusion_margin;
  const double x0 = -jaws.jaw_length + jaws.tip_overhang;
  solid.lo = Vector3d(x0 - m, -opt.jaw_gap / 2 - jaws.jaw_thickness - m, -jaws.jaw_width / 2 - m);
  solid.hi = Vector3d(jaws.tip_overhang + m, opt.jaw_gap / 2 + jaws.jaw_thickness + m, jaws.jaw_width / 2 + m);
  solid.shaft_x0 = x0;
  solid.shaft_x1 = x0 - opt.shaft_length;
  solid.shaft_r2 = (jaws.shaft_radius + m) * (jaws.shaft_radius + m);
  return solid;
}


// The grey-level profile across the wire at u along the unit normal nrm, in `views`' grey
// crop: samples every `step` px over +-(window + pad), detrended by the line through the
// outer 1 px at both ends. Returns the signed sub-pixel offset of the ridge's maximum within
// +-window (a least-squares parabola over +-0.75 px around the best sample) and its contrast
// over the baseline; nullopt when there is no interior maximum.
struct RidgePeak {
  double offset = 0, contrast = 0, baseline = 0;
};

std::optional<RidgePeak> ridgePeak(const ViewData& v, const Vector2d& u, const Vector2d& nrm,
                                   double window) {
  constexpr double step = 0.25, pad = 1.25;
  constexpr int h = 3;  // parabola half-width in samples
  const int m = static_cast<int>(std::ceil(window / step));
  const int mo = m + static_cast<int>(std::ceil(pad / step));
  double f[2 * 64 + 1];
  if (mo > 64) return std::nullopt;
  for (int j = -mo; j <= mo; ++j) {
    const Vector2d q = u + (j * step) * nrm;
    f[j + mo] = bicubic(v.grey, q.x() - v.grey_origin.x, q.y() - v.grey_origin.y);
  }
  const int k = static_cast<int>(std::round(1.0 / step));
  double a0 = 0, a1 = 0, a2 = 0, c0 = 0, c1 = 0;
  for (int j = -mo; j <= mo; ++j) {
    if (std::abs(j) < mo - k) continue;
    const double s = j * step;
    a0 += 1;
    a1 += s;
    a2 += s * s;
    c0 += f[j + mo];
    c1 += s * f[j + mo];
  }
  const double det = a0 * a2 - a1 * a1;
  const double slope = (a0 * c1 - a1 * c0) / det, icpt = (a2 * c0 - a1 * c1) / det;
  for (int j = -mo; j <= mo; ++j) f[j + mo] -= icpt + slope * j * step;
  int best = mo - m;
  for (int j = -m; j <= m; ++j)
    if (f[j + mo] > f[best]) best = j + mo;
  if (best < mo - m + h || best > mo + m - h) return std::nullopt;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0, b0 = 0, b1 = 0, b2 = 0;
  for (int j = -h; j <= h; ++j) {
    const double s = j * step, y = f[best + j], ss = s * s;
    s1 += s;
    s2 += ss;
    s3 += ss * s;
    s4 += ss * ss;
    b0 += y;
    b1 += s * y;
    b2 += ss * y;
  }
  Eigen::Matrix3d A;
  A << s4, s3, s2, s3, s2, s1, s2, s1, 2 * h + 1;
  const Eigen::Vector3d c = A.ldlt().solve(Eigen::Vector3d(b2, b1, b0));
  if (!(c[0] < 0)) return std::nullopt;
  const double off = std::clamp(-c[1] / (2 * c[0]), -h * step, h * step);
  return RidgePeak{(best - mo) * step + off, f[best], icpt};
}

// The centreline fit (see the header): Gauss-Newton on the 4 offset parameters (in units of
// the range) over the signed distances, along the projected arc's normal, from the model's
// visible projected samples to the wire's grey-level ridge, in all views jointly.
struct CentrelineFit {
  std::array<double, 4> x{0, 0, 0, 0};
  int visible = 0;      // visible samples over the views at x
  int matched = 0;      // ... with a ridge within centreline_huber of the projected arc
  double contrast = 0;  // mean ridge contrast of the matched samples, grey levels
  bool ok = false;      // enough ridge samples at every iteration
};

CentrelineFit fitCentreline(const std::vector<ViewData>& views, const NeedleModel& needle,
                            const DriverSolid& solid, const std::array<double, 4>& start,
                            const NeedleDetectorOptions& opt) {
  const geom::Pose nominal = needle.T_d_n_nominal();
  const int n = std::max(2, opt.centreline_points);
  constexpr double dphi = 1e-3, eps = 1e-4;
  CentrelineFit out;
  out.x = start;
  out.ok = true;
  // One pass over the samples at out.x: the normal equations and the match statistics.
  const auto measure = [&](double window, Eigen::Matrix4d& JtJ, Eigen::Vector4d& Jte) {
    JtJ.setZero();
    Jte.setZero();
    out.visible = out.matched = 0;
    out.contrast = 0;
    int count = 0;
    // The pose and its forward-difference perturbations (one per parameter).
    std::array<geom::Pose, 5> T_d_n_k;
    for (int k = 0; k < 5; ++k) {
      std::array<double, 4> xk = out.x;
      if (k > 0) xk[k - 1] += eps;
      T_d_n_k[k] = offsetPose(fromUnit(xk.data(), opt.range)) * nominal;
    }
    for (const ViewData& v : views) {
      const CameraModel& cam = v.view->camera;
      const geom::Pose T_c_n = v.view->T_c_d * T_d_n_k[0];
      for (int i = 0; i < n; ++i) {
        const double phi = needle.arc * (i + 0.5) / n;
        const Vector3d p_n = needle.point(phi);
        const Vector3d p_c = T_c_n * p_n;
        if (p_c.z() <= 1e-3 || solid.hides(T_d_n_k[0] * p_n, v.camera_in_d)) continue;
        ++out.visible;
        const Vector2d u = cam.project(p_c);
        const Vector2d t = cam.project(T_c_n * needle.point(phi + dphi)) -
                           cam.project(T_c_n * needle.point(phi - dphi));
        if (t.norm() < 1e-9) continue;
        const Vector2d nrm = Vector2d(-t.y(), t.x()).normalized();
        const std::optional<RidgePeak> peak = ridgePeak(v, u, nrm, window);
        if (!peak || peak->contrast < opt.centreline_min_contrast) continue;
        const double e = peak->offset;
        if (std::abs(e) <= opt.centreline_huber) {
          ++out.matched;
          out.contrast += peak->contrast;
        }
        Eigen::Vector4d J;
        for (int k = 0; k < 4; ++k)
          J[k] = nrm.dot(cam.project(v.view->T_c_d * T_d_n_k[k + 1] * p_n) - u) / eps;
        const double w = std::abs(e) <= opt.centreline_huber ? 1.0 : opt.centreline_huber / std::abs(e);
        JtJ += w * J * J.transpose();
        Jte += w * e * J;
        ++count;
      }
    }
    if (out.matched > 0) out.contrast /= out.matched;
    return count;
  };
  Eigen::Matrix4d JtJ;
  Eigen::Vector4d Jte;
  for (int iter = 0; iter < opt.centreline_iterations; ++iter) {
    const double window = std::max(opt.centreline_window_min,
                                   opt.centreline_window * std::pow(0.7, iter));
    if (measure(window, JtJ, Jte) < 8) {
      out.ok = false;
      break;
    }
    JtJ.diagonal().array() += opt.centreline_damping * JtJ.trace() / 4 + 1e-12;
    const Eigen::Vector4d dx = JtJ.ldlt().solve(Jte);
    for (int k = 0; k < 4; ++k) out.x[k] = std::clamp(out.x[k] + dx[k], -1.0, 1.0);
    if (dx.norm() < 1e-5) break;
  }
  measure(opt.centreline_window_min, JtJ, Jte);
  return out;
}

}  // namespace

double needleScore(const std::vector<NeedleView>& views, const NeedleModel& needle,
                   const JawModel& jaws, const NeedleOffset& offset,
                   const NeedleDetectorOptions& opt) {
  std::vector<cv::Rect> rois;
  const std::vector<ViewData> used = prepareViews(views, needle, opt, rois);
  if (used.empty()) return 0;
  const DriverSolid solid = driverSolid(jaws, opt);
  Scorer scorer{used, needle, solid, needle.T_d_n_nominal(), opt.length_penalty};
  return scorer(offset, needle.arcPoints(std::max(2, opt.score_points)), false);
}

NeedleOffset fitNeedleCentreline(const std::vector<NeedleView>& views, const NeedleModel& needle,
                                 const JawModel& jaws, const NeedleOffset& start,
                                 const NeedleDetectorOptions& opt) {
  std::vector<cv::Rect> rois;
  const std::vector<ViewData> used = prepareViews(views, needle, opt, rois);
  if (used.empty()) return start;
  const NeedleSearchRange& r = opt.range;
  const std::array<double, 4> x{(start.tx - r.centre.tx) / r.tx, (start.rx - r.centre.rx) / r.rx,
                                (start.ry - r.centre.ry) / r.ry, (start.rz - r.centre.rz) / r.rz};
  const CentrelineFit fit = fitCentreline(used, needle, driverSolid(jaws, opt), x, opt);
  return fromUnit(fit.x.data(), r);
}

NeedleDetection detectNeedle(const std::vector<NeedleView>& views, const NeedleModel& needle,
                             const JawModel& jaws, const NeedleDetectorOptions& opt) {
  NeedleDetection result;
  const std::vector<ViewData> used = prepareViews(views, needle, opt, result.rois);
  if (used.empty()) {
    result.status = NeedleStatus::NotInView;
    result.message = "no camera sees the needle's search region";
    return result;
  }

  const DriverSolid solid = driverSolid(jaws, opt);
  Scorer scorer{used, needle, solid, needle.T_d_n_nominal(), opt.length_penalty};

  // Coarse grid on the blurred response.
  const std::vector<Vector3d> model = needle.arcPoints(std::max(2, opt.model_points));
  const std::vector<Vector3d> samples = needle.arcPoints(std::max(2, opt.score_points));
  const NeedleSearchRange& r = opt.range;
  const auto grid = [](int n, int i) { return n <= 1 ? 0.0 : -1.0 + 2.0 * i / (n - 1); };
  struct Cell {
    std::array<int, 4> idx;
    double score;
  };
  std::vector<Cell> cells;
  cells.reserve(static_cast<std::size_t>(opt.grid_tx) * opt.grid_rx * opt.grid_ry * opt.grid_rz);
  for (int a = 0; a < opt.grid_tx; ++a)
    for (int b = 0; b < opt.grid_rx; ++b)
      for (int c = 0; c < opt.grid_ry; ++c)
        for (int d = 0; d < opt.grid_rz; ++d) {
          const NeedleOffset o = r.at(grid(opt.grid_tx, a), grid(opt.grid_rx, b), grid(opt.grid_ry, c),
                                      grid(opt.grid_rz, d));
          cells.push_back({{a, b, c, d}, scorer(o, model, true)});
        }
  std::sort(cells.begin(), cells.end(), [](const Cell& p, const Cell& q) { return p.score > q.score; });
  std::vector<Cell> starts;
  for (const Cell& cell : cells) {
    if (static_cast<int>(starts.size()) >= opt.refine_starts) break;
    bool apart = true;
    for (const Cell& s : starts) {
      int dist = 0;
      for (int k = 0; k < 4; ++k) dist = std::max(dist, std::abs(cell.idx[k] - s.idx[k]));
      if (dist < 2) apart = false;
    }
    if (apart) starts.push_back(cell);
  }

  // Refinement on the sharp response, in units of the range (BOBYQA within the bounds).
  RefineData data{&scorer, &samples, &r};
  double best = -1;
  std::array<double, 4> best_x{0, 0, 0, 0};
  for (const Cell& s : starts) {
    std::vector<double> x{grid(opt.grid_tx, s.idx[0]), grid(opt.grid_rx, s.idx[1]),
                          grid(opt.grid_ry, s.idx[2]), grid(opt.grid_rz, s.idx[3])};
    nlopt::opt solver(nlopt::LN_BOBYQA, 4);
    solver.set_lower_bounds(std::vector<double>(4, -1.0));
    solver.set_upper_bounds(std::vector<double>(4, 1.0));
    solver.set_max_objective(refineObjective, &data);
    solver.set_maxeval(opt.max_evaluations);
    solver.set_xtol_abs(1e-4);
    // Initial steps about half a grid cell.
    solver.set_initial_step(std::vector<double>{1.0 / std::max(1, opt.grid_tx - 1),
                                                1.0 / std::max(1, opt.grid_rx - 1),
                                                1.0 / std::max(1, opt.grid_ry - 1),
                                                1.0 / std::max(1, opt.grid_rz - 1)});
    double value = 0;
    try {
      solver.optimize(x, value);
    } catch (const std::exception&) {
      value = refineObjective(4, x.data(), nullptr, &data);  // keep the last iterate
    }
    if (value > best) {
      best = value;
      std::copy(x.begin(), x.end(), best_x.begin());
    }
  }

  // The evidence for a needle: at the search's best pose.
  result.objective = best;
  scorer(fromUnit(best_x.data(), r), samples, false);
  double nominal = 0;
  for (const ViewData& v : used) nominal += v.nominal_length;
  result.coverage = scorer.visible_length / std::max(1e-9, nominal);
  result.score = scorer.visible_length > 0 ? scorer.response_length / scorer.visible_length : 0;
  double mean = 0, var = 0;
  for (const ViewData& v : used) {
    mean += v.mean / used.size();
    var += v.stddev * v.stddev / used.size();
  }
  result.background = mean;
  result.contrast = (result.score - mean) / std::max(1e-9, std::sqrt(var));

  // The pose: the centreline fit from the search's best pose.
  if (opt.centreline_iterations > 0) {
    const CentrelineFit fit = fitCentreline(used, needle, solid, best_x, opt);
    result.ridge_samples = fit.matched;
    result.ridge_contrast = fit.contrast;
    result.ridge_share = fit.visible > 0 ? static_cast<double>(fit.matched) / fit.visible : 0;
    if (fit.ok) best_x = fit.x;
  }
  result.offset = fromUnit(best_x.data(), r);
  result.T_d_n = T_d_n(needle, result.offset);
  result.evaluations = scorer.evaluations;
  if (result.objective >= opt.min_objective && result.score >= opt.min_score &&
      result.contrast >= opt.min_contrast && result.coverage >= opt.min_coverage &&
      (opt.centreline_iterations <= 0 || result.ridge_contrast >= opt.min_ridge_contrast)) {
    result.status = NeedleStatus::Found;
  } else {
    result.status = NeedleStatus::NoNeedle;
    result.message = "the best needle pose's response (" + std::to_string(result.score) +
                     " over " + std::to_string(result.coverage) +
                     " of the arc, ridge contrast " + std::to_string(result.ridge_contrast) +
                     " grey levels) is indistinguishable from the background";
  }
  return result;
}

}  // namespace stentsew::vision
