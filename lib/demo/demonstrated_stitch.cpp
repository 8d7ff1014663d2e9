#include "demo/demonstrated_stitch.hpp"

#include <fmt/core.h>

#include <cmath>
#include <stdexcept>

namespace stentsew::demo {
namespace {

struct Run {
  std::size_t first = 0, last = 0;  // samples under the surface, inclusive
  double depth = 0;
};

}  // namespace

TrialStitch measureTrialStitch(const Trial& trial, const DemoMeta& meta, const StitchMeasureOptions& options) {
  const Eigen::Vector3d o_s0 = meta.T_m_s0.translation();
  const double R0 = std::hypot(o_s0.x(), o_s0.y());
  if (!(R0 > 0)) throw std::invalid_argument("measureTrialStitch: slot s0 on the mandrel axis");
  if (trial.size() < 2 || trial.T_c_m.size() != trial.size() || trial.T_c_n.size() != trial.size())
    throw std::invalid_argument("measureTrialStitch: " + trial.file + ": fewer than 2 samples");
  TrialStitch out;
  out.trial = trial.file;
  const auto height = [R0](const Eigen::Vector3d& p_m) { return std::hypot(p_m.x(), p_m.y()) - R0; };

  const geom::Pose T_m_c = geom::meanPose(trial.T_c_m).inverse();
  const Eigen::Vector3d tip_n = meta.needle.tip();
  std::vector<Eigen::Vector3d> tip_m(trial.size());
  std::vector<double> h(trial.size());
  for (std::size_t i = 0; i < trial.size(); ++i) {
    tip_m[i] = T_m_c * (trial.T_c_n[i] * tip_n);
    h[i] = height(tip_m[i]);
  }

  // Runs under the surface, merged across short gaps above it.
  std::vector<Run> runs;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!(h[i] < 0)) continue;
    if (!runs.empty() && trial.t[i] - trial.t[runs.back().last] <= options.merge_gap + 1e-12) {
      runs.back().last = i;
    } else {
      runs.push_back({i, i, 0});
    }
    runs.back().depth = std::max(runs.back().depth, -h[i]);
  }
  const Run* best = nullptr;
  for (const Run& r : runs)
    if (r.depth >= options.min_depth &&
        (!best || trial.t[r.last] - trial.t[r.first] > trial.t[best->last] - trial.t[best->first]))
      best = &r;
  if (!best) {
    double deepest = 0;
    for (const Run& r : runs) deepest = std::max(deepest, r.depth);
    out.message = fmt::format("the needle's tip never went {:.2f} mm under the fabric (deepest {:.3f} mm)",
                              1e3 * options.min_depth, 1e3 * deepest);
    return out;
  }
  if (best->first == 0 || best->last + 1 == h.size()) {
    out.message = fmt::format("the needle's tip is under the fabric at the trial's {} (t = {:.2f} s)",
                              best->first == 0 ? "start" : "end", trial.t[best->first == 0 ? 0 : h.size() - 1]);
    return out;
  }
  // The needle's circle while its tip is under the fabric: the mean of the needle frame's
  // origins (the circle's centre) and z axes (its normal).
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), z = Eigen::Vector3d::Zero();
  for (std::size_t i = best->first; i <= best->last; ++i) {
    const geom::Pose T_m_n = T_m_c * trial.T_c_n[i];
    c += T_m_n.translation();
    z += T_m_n.linear().col(2);
  }
  c /= static_cast<double>(best->last - best->first + 1);
  z.normalize();
  const Eigen::Vector3d u = z.unitOrthogonal(), v = z.cross(u);
  const double r = meta.needle.radius;
  const auto on_circle = [&](double phi) { return Eigen::Vector3d(c + r * (std::cos(phi) * u + std::sin(phi) * v)); };
  const auto circle_height = [&](double phi) { return height(on_circle(phi)); };
  // The circle's crossing nearest the tip's own crossing between samples `above` and
  // `below` (h[above] >= 0 > h[below]).
  const auto crossing = [&](std::size_t above, std::size_t below, double& t, Eigen::Vector3d& p_m) {
    const double s = h[above] / (h[above] - h[below]);
    t = trial.t[above] + s * (trial.t[below] - trial.t[above]);
    const Eigen::Vector3d raw = tip_m[above] + s * (tip_m[below] - tip_m[above]);
    const double phi0 = std::atan2((raw - c).dot(v), (raw - c).dot(u));
    constexpr int kSteps = 200;
    constexpr double kReach = 0.6;  // rad either side of the raw crossing
    double best_phi = NAN, best_gap = INFINITY;
    double a = phi0 - kReach, ha = circle_height(a);
    for (int k = 1; k <= kSteps; ++k) {
      double b = phi0 - kReach + 2 * kReach * k / kSteps, hb = circle_height(b);
      if ((ha < 0) != (hb < 0)) {
        double lo = a, hi = b, hlo = ha;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi), hm = circle_height(mid);
          if ((hm < 0) == (hlo < 0)) lo = mid, hlo = hm;
          else hi = mid;
        }
        const double root = 0.5 * (lo + hi);
        if (std::abs(root - phi0) < best_gap) best_gap = std::abs(root - phi0), best_phi = root;
      }
      a = b;
      ha = hb;
    }
    if (!std::isfinite(best_phi)) return false;
    p_m = on_circle(best_phi);
    return true;
  };
  Eigen::Vector3d entry_m, exit_m;
  if (!crossing(best->first - 1, best->first, out.t_entry, entry_m) ||
      !crossing(best->last + 1, best->last, out.t_exit, exit_m)) {
    out.message = fmt::format("the needle's circle does not cross the fabric near where its tip did (t = {:.2f}-{:.2f} s)",
                              trial.t[best->first], trial.t[best->last]);
    return out;
  }
  const double dtheta = std::remainder(std::atan2(exit_m.y(), exit_m.x()) - std::atan2(entry_m.y(), entry_m.x()), 2 * M_PI);
  out.size = std::hypot(R0 * dtheta, exit_m.z() - entry_m.z());
  const geom::Pose T_s0_m = meta.T_m_s0.inverse();
  out.entry_s0 = T_s0_m * entry_m;
  out.exit_s0 = T_s0_m * exit_m;
  out.depth = best->depth;
  out.found = true;
  return out;
}

DemonstratedStitch measureDemonstratedStitch(const std::vector<Trial>& trials, const DemoMeta& meta,
                                             const StitchMeasureOptions& options) {
  DemonstratedStitch d;
  double sum = 0, sum2 = 0;
  for (const Trial& t : trials) {
    d.trials.push_back(measureTrialStitch(t, meta, options));
    if (!d.trials.back().found) continue;
    ++d.found;
    sum += d.trials.back().size;
  }
  if (d.found == 0) return d;
  d.size_mean = sum / d.found;
  for (const TrialStitch& s : d.trials)
    if (s.found) sum2 += (s.size - d.size_mean) * (s.size - d.size_mean);
  d.size_sd = d.found > 1 ? std::sqrt(sum2 / (d.found - 1)) : 0.0;
  return d;
}

}  // namespace stentsew::demo
