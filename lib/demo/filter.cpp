#include "demo/filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "geom/so3.hpp"

namespace stentsew::demo {

using Section = Eigen::Matrix<double, 6, 1>;

Butterworth butterworthLowPass(int order, double cutoff_hz, double rate_hz) {
  if (order < 1 || order > 8) throw std::invalid_argument("butterworthLowPass: order must be 1..8");
  if (!(rate_hz > 0) || !(cutoff_hz > 0) || !(cutoff_hz < rate_hz / 2))
    throw std::invalid_argument("butterworthLowPass: cutoff must be in (0, rate / 2)");
  // Analog prototype poles on the circle of the pre-warped cutoff, mapped by the bilinear
  // transform z = (2 fs + p) / (2 fs - p); all zeros at z = -1. Each section has unit DC gain.
  const double fs2 = 2 * rate_hz;
  const double wc = fs2 * std::tan(M_PI * cutoff_hz / rate_hz);
  Butterworth f;
  for (int k = 0; k < order / 2; ++k) {
    const std::complex<double> p = wc * std::polar(1.0, M_PI * (2.0 * k + order + 1) / (2.0 * order));
    const std::complex<double> z = (fs2 + p) / (fs2 - p);
    const double a1 = -2 * z.real(), a2 = std::norm(z);
    const double g = (1 + a1 + a2) / 4;
    Section s;
    s << g, 2 * g, g, 1, a1, a2;
    f.sections.push_back(s);
  }
  if (order % 2 == 1) {
    const double p = -wc;
    const double z = (fs2 + p) / (fs2 - p);
    const double g = (1 - z) / 2;
    Section s;
    s << g, g, 0, 1, -z, 0;
    f.sections.push_back(s);
  }
  return f;
}

namespace {

// One pass through the cascade (transposed direct form II), starting from the steady state
// of a constant input equal to x[0] (every section has unit DC gain).
void cascade(const Butterworth& f, std::vector<double>& x) {
  for (const Section& s : f.sections) {
    const double b0 = s[0], b1 = s[1], b2 = s[2], a1 = s[4], a2 = s[5];
    double z2 = (b2 - a2) * x[0];
    double z1 = (b1 - a1) * x[0] + z2;
    for (double& v : x) {
      const double in = v;
      const double y = b0 * in + z1;
      z1 = b1 * in - a1 * y + z2;
      z2 = b2 * in - a2 * y;
      v = y;
    }
  }
}

}  // namespace

std::vector<double> filtfilt(const Butterworth& filter, const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n < 2 || filter.sections.empty()) return x;
  const std::size_t pad = std::min<std::size_t>(3 * (2 * filter.sections.size() + 1), n - 1);
  std::vector<double> e;
  e.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) e.push_back(2 * x[0] - x[i]);
  e.insert(e.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) e.push_back(2 * x[n - 1] - x[n - 1 - i]);
  cascade(filter, e);
  std::reverse(e.begin(), e.end());
  cascade(filter, e);
  std::reverse(e.begin(), e.end());
  return std::vector<double>(e.begin() + pad, e.begin() + pad + n);
}

namespace {

// Rotation vectors of R_ref^T R_i, unwrapped along the sequence: among the equivalent
// vectors w + 2 pi k w/|w| the one nearest the previous sample's is taken.
std::vector<Eigen::Vector3d> unwrappedLog(const Eigen::Matrix3d& R_ref, const std::vector<geom::Pose>& poses) {
  std::vector<Eigen::Vector3d> out(poses.size());
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Eigen::Vector3d w = geom::logSO3(R_ref.transpose() * poses[i].linear());
    const double angle = w.norm();
    const Eigen::Vector3d u = angle > 1e-9 ? Eigen::Vector3d(w / angle)
                              : prev.norm() > 1e-9 ? Eigen::Vector3d(prev.normalized())
                                                   : Eigen::Vector3d::UnitX();
    if (i > 0) w += 2 * M_PI * std::round((prev.dot(u) - angle) / (2 * M_PI)) * u;
    out[i] = prev = w;
  }
  return out;
}

void filterVectors(const Butterworth& f, std::vector<Eigen::Vector3d>& v) {
  std::vector<double> c(v.size());
  for (int d = 0; d < 3; ++d) {
    for (std::size_t i = 0; i < v.size(); ++i) c[i] = v[i][d];
    c = filtfilt(f, c);
    for (std::size_t i = 0; i < v.size(); ++i) v[i][d] = c[i];
  }
}

}  // namespace

std::vector<geom::Pose> lowPassPoses(const std::vector<geom::Pose>& poses, double rate_hz,
                                     const FilterOptions& options) {
  const std::size_t n = poses.size();
  if (n < 2) return poses;
  const Butterworth f = butterworthLowPass(options.order, options.cutoff_hz, rate_hz);

  std::vector<Eigen::Vector3d> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = poses[i].translation();
  filterVectors(f, p);

  // The reference: the mean of the path unwrapped from its first sample, so that the path
  // is centred on it (a full turn then spans -pi..pi, away from the chart's singular |w| = 2 pi).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : unwrappedLog(poses[0].linear(), poses)) mean += v / double(n);
  const Eigen::Matrix3d R_ref = poses[0].linear() * geom::expSO3(mean);
  // Pass 1: filter in the tangent space at R_ref.
  std::vector<Eigen::Vector3d> w = unwrappedLog(R_ref, poses);
  filterVectors(f, w);
  std::vector<Eigen::Matrix3d> R(n);
  for (std::size_t i = 0; i < n; ++i) R[i] = R_ref * geom::expSO3(w[i]);
  // Pass 2: filter the (small) residuals in the tangent space of the pass-1 result, which
  // removes the distortion of a single chart far from R_ref.
  std::vector<Eigen::Vector3d> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = geom::logSO3(R[i].transpose() * poses[i].linear());
  filterVectors(f, d);

  std::vector<geom::Pose> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = geom::makePose(R[i] * geom::expSO3(d[i]), p[i]);
  return out;
}

Trial lowPass(const Trial& trial, const FilterOptions& options) {
  Trial out = trial;
  const std::size_t n = trial.size();
  if (n < 2) return out;
  const double rate = double(n - 1) / (trial.t.back() - trial.t.front());
  out.T_c_dA = lowPassPoses(trial.T_c_dA, rate, options);
  out.T_c_dB = lowPassPoses(trial.T_c_dB, rate, options);
  out.T_c_m = lowPassPoses(trial.T_c_m, rate, options);
  out.T_c_n = lowPassPoses(trial.T_c_n, rate, options);
  return out;
}

}  // namespace stentsew::demo
