#include "learn/plots.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "geom/so3.hpp"

namespace stentsew::learn {
namespace {

constexpr double kPanelW = 460, kPanelH = 170, kLeft = 70, kTop = 50, kGapX = 90, kGapY = 55;
const char* const kNames[6] = {"x", "y", "z", "rx", "ry", "rz"};
const char* const kUnits[6] = {"mm", "mm", "mm", "deg", "deg", "deg"};

double unitScale(int d) { return d < 3 ? 1e3 : 180 / M_PI; }

struct Axes {
  double x0, y0, t_max, lo, hi;
  double X(double t) const { return x0 + kPanelW * t / t_max; }
  double Y(double v) const { return y0 + kPanelH * (hi - v) / (hi - lo); }
};

std::string polyline(const std::vector<double>& t, const std::vector<double>& v, const Axes& a,
                     const char* style) {
  std::string pts;
  for (std::size_t k = 0; k < t.size(); ++k) pts += fmt::format("{:.1f},{:.1f} ", a.X(t[k]), a.Y(v[k]));
  return fmt::format("<polyline points=\"{}\" fill=\"none\" {}/>\n", pts, style);
}

std::string frame(const Axes& a, const std::string& label, double t_max) {
  std::string s = fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>\n", a.x0,
      a.y0, kPanelW, kPanelH);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:.3g}</text>\n", a.x0 - 4, a.y0 + 10, a.hi);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:.3g}</text>\n", a.x0 - 4,
                   a.y0 + kPanelH, a.lo);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\" font-weight=\"bold\">{}</text>\n",
                   a.x0 - 4, a.y0 + kPanelH / 2 + 5, label);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">0</text>\n", a.x0, a.y0 + kPanelH + 14);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:.2f} s</text>\n", a.x0 + kPanelW,
                   a.y0 + kPanelH + 14, t_max);
  return s;
}

}  // namespace

geom::Vector6d meanCoordinates(const Primitive& p, std::size_t k) {
  geom::Vector6d x;
  x.head<3>() = p.mean[k].translation();
  x.tail<3>() = geom::logSO3(p.R_mean.transpose() * p.mean[k].linear());
  return x;
}

std::string primitivePlotSvg(const Primitive& p, const std::vector<AlignedDemo>& demos) {
  const double W = kLeft + 2 * kPanelW + kGapX + 20;
  const double strip_top = kTop + 3 * (kPanelH + kGapY);
  const double H = strip_top + kPanelH + 50;
  double t_max = p.t.empty() ? 1.0 : p.t.back();
  for (const auto& d : demos)
    if (!d.t.empty()) t_max = std::max(t_max, d.t.back());
  t_max = std::max(t_max, 1e-6);

  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" font-family=\"sans-serif\" "
      "font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      W, H);
  s += fmt::format(
      "<text x=\"{}\" y=\"22\" font-size=\"14\" font-weight=\"bold\">Primitive {}: {} in {} (K = {}, {} "
      "demonstrations; demonstrated {:.2f} s, with R {:.2f} s)</text>\n",
      kLeft, p.index, p.tool, p.frame, p.K, p.trials, p.duration_demo, p.duration_scaled);
  s += fmt::format(
      "<text x=\"{}\" y=\"38\" fill=\"#555\">grey: aligned demonstrations; blue: GMR mean; band: 2 sigma; "
      "rotation vector about the mean orientation</text>\n",
      kLeft);

  const std::size_t n = p.t.size();
  for (int d = 0; d < 6; ++d) {
    const double scale = unitScale(d);
    std::vector<double> mean(n), upper(n), lower(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double m = meanCoordinates(p, k)[d], sd = std::sqrt(std::max(0.0, p.covariance[k](d, d)));
      mean[k] = m * scale;
      upper[k] = (m + 2 * sd) * scale;
      lower[k] = (m - 2 * sd) * scale;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t k = 0; k < n; ++k) {
      lo = std::min(lo, lower[k]);
      hi = std::max(hi, upper[k]);
    }
    std::vector<std::vector<double>> curves;
    for (const auto& demo : demos) {
      std::vector<double> c(demo.x.size());
      for (std::size_t k = 0; k < c.size(); ++k) {
        c[k] = demo.x[k][d] * scale;
        lo = std::min(lo, c[k]);
        hi = std::max(hi, c[k]);
      }
      curves.push_back(std::move(c));
    }
    if (!(hi > lo)) {
      lo = (std::isfinite(lo) ? lo : 0) - 1;
      hi = lo + 2;
    }
    const double pad = 0.05 * (hi - lo);
    const Axes a{kLeft + (d / 3) * (kPanelW + kGapX), kTop + (d % 3) * (kPanelH + kGapY), t_max, lo - pad,
                 hi + pad};
    s += frame(a, fmt::format("{} ({})", kNames[d], kUnits[d]), t_max);
    if (n > 0) {
      std::string band;
      for (std::size_t k = 0; k < n; ++k) band += fmt::format("{:.1f},{:.1f} ", a.X(p.t[k]), a.Y(upper[k]));
      for (std::size_t k = n; k-- > 0;) band += fmt::format("{:.1f},{:.1f} ", a.X(p.t[k]), a.Y(lower[k]));
      s += fmt::format("<polygon points=\"{}\" fill=\"#2a6fb0\" fill-opacity=\"0.2\" stroke=\"none\"/>\n", band);
    }
    for (std::size_t i = 0; i < demos.size(); ++i)
      s += polyline(demos[i].t, curves[i], a, "stroke=\"#888\" stroke-width=\"0.8\"");
    s += polyline(p.t, mean, a, "stroke=\"#2a6fb0\" stroke-width=\"2\"");
  }

  // Speed ratio R (left axis) and the spreads normalised by their maxima.
  const Axes a{kLeft, strip_top, t_max, 0, 2.5};
  s += frame(a, "R", t_max);
  s += fmt::format(
      "<text x=\"{}\" y=\"{:.1f}\" fill=\"#555\">R (black, duration factor: 2 = twice as slow), translation "
      "spread (orange, max {:.2f} mm) and rotation spread (green, max {:.1f} deg), spreads scaled to 0-2</text>\n",
      kLeft, strip_top - 8,
      1e3 * (p.translation_spread.empty() ? 0
                                          : *std::max_element(p.translation_spread.begin(), p.translation_spread.end())),
      p.rotation_spread_deg.empty() ? 0 : *std::max_element(p.rotation_spread_deg.begin(), p.rotation_spread_deg.end()));
  auto normalised = [](std::vector<double> v) {
    const double m = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    for (double& x : v) x = m > 0 ? 2 * x / m : 0;
    return v;
  };
  s += polyline(p.t, normalised(p.translation_spread), a, "stroke=\"#e08a1e\" stroke-width=\"1.2\"");
  s += polyline(p.t, normalised(p.rotation_spread_deg), a, "stroke=\"#3a9a3a\" stroke-width=\"1.2\"");
  std::string steps;
  for (std::size_t k = 0; k < n; ++k) {
    const double t1 = k + 1 < n ? p.t[k + 1] : p.t[k];
    steps += fmt::format("{:.1f},{:.1f} {:.1f},{:.1f} ", a.X(p.t[k]), a.Y(p.speed_ratio[k]), a.X(t1),
                         a.Y(p.speed_ratio[k]));
  }
  s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"#111\" stroke-width=\"1.5\"/>\n", steps);
  s += "</svg>\n";
  return s;
}

}  // namespace stentsew::learn
