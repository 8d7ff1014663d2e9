#pragma once
// A software renderer of the cell's cameras, for tests, the simulated cell and recordings.
//
// Image formation: every object is a set of planar convex facets (prism faces and caps, jaw
// boxes, faceted cylinders, the needle as a tube of the wire's diameter along its arc).
// Each facet is rasterised into an undistorted pinhole canvas at `supersample` x the output
// resolution by intersecting the sample's ray with the facet's plane (exact depth and
// texture coordinates), with a z-buffer for occlusion. Curved surfaces are shaded with
// their analytic normals (Lambert + Blinn highlight on metal). The canvas is resampled
// through the camera's lens distortion (CameraModel::undistortPixel per output sub-sample,
// bilinear), area-averaged to the output pixels, then blurred, lit and noised per the
// NoiseModel. Pixel (u, v) covers [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5] as in
// CameraModel. Facets with a vertex closer than `near` to the camera are not drawn.
//
// Static layer (RenderOptions::static_layer): a renderer keeps the canvas of the items that
// stood still (within still_tolerance of their pose in `still_renders` renders in a row, the
// camera too) over the background, and draws only the others on a copy of it: during a
// stitch the mandrel and a waiting driver are drawn once, not in every frame. The image is
// that of the items at the poses the layer was drawn with (within still_tolerance, ~1e-4 px
// at the cell's distances), sampled where that render's jitter put the samples.
//
// Ground truth (separately from the image): for every marker of every adaptor its four
// corners projected with CameraModel::project (distorted pixels, OpenCV order), T_c_marker
// and the fraction of its area that is visible (0 when facing away, occluded or out of
// the image); every body's pose; per driver T_c_d and, when it holds a needle, T_d_n and
// the needle model's points (NeedleModel::arcPoints) projected.
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim/noise_model.hpp"
#include "sim/scene.hpp"
#include "vision/camera_model.hpp"

namespace stentsew::sim {

struct RenderOptions {
  int supersample = 3;      // samples per pixel along each axis (>= 1)
  // Jittered sampling (cameras without distortion): every sample at a random place within
  // its cell, from a tile of offsets laid from a random place per render (the seed), so an
  // edge is not quantised to 1 / supersample px the same way in every frame of a static
  // scene (a bias no averaging over frames removes). Noisier single frames.
  bool jitter = false;
  NoiseModel noise;
  double near = 0.02;       // m
  int needle_truth_points = 10;  // the paper's needle model: 10 points along the arc
  bool static_layer = true;
  double still_tolerance = 1e-7;  // m, and rad per rotation-matrix entry
  int still_renders = 3;          // renders at the same pose before an item joins the layer
};

struct MarkerTruth {
  std::string body;
  int id = -1;
  std::array<Eigen::Vector2d, 4> corners;  // distorted px, TL, TR, BR, BL
  geom::Pose T_c_marker;
  double visibility = 0;  // visible fraction of the marker's area in [0, 1]
  bool facing = false;    // its face is turned towards the camera
  bool fullyVisible(double tolerance = 0.01) const { return visibility >= 1 - tolerance; }
};

struct BodyTruth {
  std::string name;
  geom::Pose T_c_body;
};

struct DriverTruth {
  std::string name;
  geom::Pose T_c_d;
  bool has_needle = false;
  geom::Pose T_d_n = geom::Pose::Identity();
  std::vector<Eigen::Vector2d> needle_points;  // distorted px, swage first
};

struct Frame {
  cv::Mat image;  // CV_8UC1, camera width x height
  geom::Pose T_r_c;
  std::vector<MarkerTruth> markers;
  std::vector<BodyTruth> bodies;     // adaptors (by body name), mandrels ("mandrel<i>")
  std::vector<DriverTruth> drivers;
  const MarkerTruth* marker(int id) const;
};

struct StereoFrame {
  Frame left, right;
};

class Renderer {
 public:
  // Precondition: camera.width, height > 0; options.supersample >= 1. Throws
  // std::invalid_argument when the distortion is too strong to be resampled.
  explicit Renderer(vision::CameraModel camera, RenderOptions options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  // The scene seen by this camera at T_r_c; `seed` drives the noise. Not thread-safe: the
  // renderer reuses its buffers (one Renderer per thread).
  Frame render(const Scene& scene, const geom::Pose& T_r_c, std::uint64_t seed) const;

  const vision::CameraModel& camera() const { return camera_; }
  const RenderOptions& options() const { return options_; }

 private:
  struct Cache;
  vision::CameraModel camera_;
  RenderOptions options_;
  std::unique_ptr<Cache> cache_;
};

// A stereo camera's two renderers: the left camera at T_r_l, the right one at
// T_r_l * stereo.T_l_r. The right image's noise uses a seed derived from `seed`.
class StereoRenderer {
 public:
  explicit StereoRenderer(const vision::StereoCamera& stereo, RenderOptions options = {});
  StereoFrame render(const Scene& scene, const geom::Pose& T_r_l, std::uint64_t seed) const;
  const Renderer& left() const { return left_; }
  const Renderer& right() const { return right_; }
  const geom::Pose& T_l_r() const { return T_l_r_; }

 private:
  Renderer left_, right_;
  geom::Pose T_l_r_;
};

}  // namespace stentsew::sim
