#pragma once
// Comparing a learned reference trajectory with a known path when their time axes differ
// (DTW maps the demonstrations onto the medoid's timing, not the generator's): every pose of
// the known path is matched to the nearest pose of the learned trajectory, densely
// interpolated (geodesically), under d^2 = |dp|^2 + (rho * dtheta)^2, and the position and
// rotation errors at the matches are reported.
#include <algorithm>
#include <cmath>
#include <vector>

#include "geom/pose.hpp"

namespace stentsew::testing {

struct PathMatch {
  double rms_position = 0, max_position = 0;          // m
  double rms_rotation_deg = 0, max_rotation_deg = 0;  // deg
  std::vector<double> matched_t;                      // learned time of each match
};

inline PathMatch matchPath(const std::vector<geom::Pose>& known, const std::vector<double>& learned_t,
                           const std::vector<geom::Pose>& learned, double rho = 0.01, int subdivisions = 20) {
  std::vector<geom::Pose> dense;
  std::vector<double> dense_t;
  for (std::size_t k = 0; k + 1 < learned.size(); ++k)
    for (int s = 0; s < subdivisions; ++s) {
      const double u = static_cast<double>(s) / subdivisions;
      dense.push_back(geom::interpolate(learned[k], learned[k + 1], u));
      dense_t.push_back(learned_t[k] + u * (learned_t[k + 1] - learned_t[k]));
    }
  dense.push_back(learned.back());
  dense_t.push_back(learned_t.back());
  PathMatch m;
  double sum_p = 0, sum_r = 0;
  for (const geom::Pose& T : known) {
    double best = INFINITY;
    std::size_t best_i = 0;
    for (std::size_t i = 0; i < dense.size(); ++i) {
      const geom::PoseError e = geom::poseError(T, dense[i]);
      const double d = e.translation * e.translation + rho * rho * e.rotation * e.rotation;
      if (d < best) {
        best = d;
        best_i = i;
      }
    }
    const geom::PoseError e = geom::poseError(T, dense[best_i]);
    sum_p += e.translation * e.translation;
    sum_r += e.rotation * e.rotation;
    m.max_position = std::max(m.max_position, e.translation);
    m.max_rotation_deg = std::max(m.max_rotation_deg, e.rotation * 180 / M_PI);
    m.matched_t.push_back(dense_t[best_i]);
  }
  m.rms_position = std::sqrt(sum_p / known.size());
  m.rms_rotation_deg = std::sqrt(sum_r / known.size()) * 180 / M_PI;
  return m;
}

}  // namespace stentsew::testing
