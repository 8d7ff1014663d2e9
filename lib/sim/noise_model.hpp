#pragma once
// The image formation after the optics (applied in this order at the output resolution):
//   radiance L in [0, 1] (albedo x shading, area-averaged over each pixel)
//   -> Gaussian blur of blur_sigma px (defocus / lens PSF; 0: none)
//   -> grey = offset + 255 gain L (1 + gradient . ((u, v) - centre) / (width, height))
//                                 (1 - vignetting (r / r_corner)^2)
//   -> + white Gaussian noise of sigma grey levels (from a generator seeded per frame)
//   -> rounded and saturated to 8 bit.
// Deterministic: the same scene, camera and seed give the same image.
#include <Eigen/Core>

namespace stentsew::sim {

struct NoiseModel {
  double sigma = 2.0;       // grey levels, additive per-pixel noise (std. deviation)
  double blur_sigma = 0.7;  // px
  double gain = 1.0;        // grey levels per 255 x radiance
  double offset = 0.0;      // grey levels
  Eigen::Vector2d gradient{0, 0};  // relative illumination change across width, height
  double vignetting = 0.0;  // relative fall-off at the image corners (0: none)

  static NoiseModel none() { return {0, 0, 1, 0, {0, 0}, 0}; }
};

}  // namespace stentsew::sim
