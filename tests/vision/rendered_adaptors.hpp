#pragma once
// Seeded sets of rendered images (lib/sim renderer, default noise model) of the cell's
// marker adaptors at the sewing area, with ground truth, for the detector and pose tests
// and the vision benchmark. Each case: one adaptor (mandrel octagon or driver pentagon,
// alternating) placed around the working distance of the cell's camera (the camera's
// distance to the sewing pose, +-30 mm in depth, +-40 / +-30 mm across), its axis across the
// view (random direction in the image plane, tilted up to +-25 deg out of it) and turned
// about its axis at random, so every face angle appears.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cell/io.hpp"
#include "cell/marker_bodies.hpp"
#include "sim/renderer.hpp"
#include "vision/io.hpp"

namespace stentsew::test {

struct RenderedAdaptor {
  vision::MarkerBody body;
  geom::Pose T_l_b;  // truth, left camera
  sim::StereoFrame frames;
};

inline std::string defaultCellFile() {
  return std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml";
}

inline const cell::CellConfig& defaultCell() {
  static const cell::CellConfig c = cell::readCellConfig(defaultCellFile());
  return c;
}

inline const vision::StereoCamera& defaultStereo() {
  static const vision::StereoCamera s = vision::readStereoCalibration(defaultCell().camera.calibration);
  return s;
}

// The camera's working distance: its distance to the sewing pose along the optical axis.
inline double workingDistance() {
  const auto& c = defaultCell();
  return (c.camera.T_w_c.inverse() * c.T_w_sew.translation()).z();
}

inline geom::Pose randomAdaptorPose(std::mt19937_64& rng, double depth) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d p(0.04 * u(rng), 0.03 * u(rng), depth + 0.03 * u(rng));
  const double yaw = M_PI * u(rng), tilt = 25 * M_PI / 180 * u(rng), roll = M_PI * u(rng);
  // Adaptor z (its axis) across the view, then turned about it.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return geom::makePose(R, p);
}

inline std::vector<RenderedAdaptor> renderAdaptors(int count, std::uint64_t seed,
                                                   sim::RenderOptions options = {}) {
  const auto& cellc = defaultCell();
  const sim::StereoRenderer renderer(defaultStereo(), options);
  std::mt19937_64 rng(seed);
  std::vector<RenderedAdaptor> out;
  for (int i = 0; i < count; ++i) {
    const bool mandrel = i % 2 == 0;
    const cell::PrismAdaptor& a = mandrel ? cellc.mandrel_adaptor : cellc.needle_drivers[i / 2 % 2].adaptor;
    const std::string name = mandrel ? "mandrel_adaptor" : (i / 2 % 2 ? "driver_B" : "driver_A");
    RenderedAdaptor r;
    r.body = cell::markerBody(a, name);
    r.T_l_b = randomAdaptorPose(rng, workingDistance());
    sim::Scene scene;
    scene.adaptors.push_back(sim::adaptorItem(a, name, r.T_l_b));
    r.frames = renderer.render(scene, geom::Pose::Identity(), seed * 1000 + i);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace stentsew::test

namespace stentsew::test {

// Renderer options for scoring sub-pixel accuracy: the default noise model (sigma 2 grey
// levels, blur 0.7 px); 8 x 8 supersampling, because with the renderer's default 3 x 3 an
// axis-aligned edge's coverage is quantised to 1/3 px steps (up to 0.17 px of error in
// the "truth" image itself).
inline sim::RenderOptions scoringOptions() {
  sim::RenderOptions o;
  o.supersample = 8;
  return o;
}

// Angle (rad) between a marker's normal and the line of sight to it.
inline double viewAngle(const geom::Pose& T_c_mk) {
  return std::acos(std::min(1.0, -T_c_mk.linear().col(2).dot(T_c_mk.translation().normalized())));
}

inline double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

}  // namespace stentsew::test
