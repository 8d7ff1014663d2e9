#pragma once
// Rendered needle-detection scenes for tests and benchmarks: the cell's needle driver A
// with its jaws near the sewing pose in the camera frame, seen by the cell's stereo camera
// (f = 1000 px, 640 x 480, 60 mm baseline), holding the needle at a NeedleOffset drawn
// uniformly over the paper's search range (or holding nothing).
//
// Jaw poses: origin within +-10 mm of the point 0.45 m below the camera; the jaws' axis x_d
// tilted 25..45 deg from the optical axis (pointing away from the camera, so the driver's
// shaft and adaptor come towards it) in any azimuth; the needle's side of the jaws (-y_d)
// turned within +-60 deg away from the shaft's image, so the shaft does not hide the arc.
#include <random>

#include "cell/io.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::test {

inline const cell::CellConfig& defaultCell() {
  static const cell::CellConfig cfg =
      cell::readCellConfig(std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml");
  return cfg;
}

inline vision::StereoCamera cellStereoCamera() {
  vision::CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 1000, 0, 319.5, 0, 1000, 239.5, 0, 0, 1;
  cam.distortion = Eigen::VectorXd::Zero(5);
  vision::StereoCamera s;
  s.left = s.right = cam;
  s.T_l_r.translation() = Eigen::Vector3d(0.06, 0, 0);
  return s;
}

struct NeedleCase {
  sim::Scene scene;
  geom::Pose T_l_d;  // jaw frame in the left camera
  bool has_needle = false;
  vision::NeedleOffset offset;
  geom::Pose T_d_n = geom::Pose::Identity();
};

inline NeedleCase randomNeedleCase(std::mt19937& rng, bool with_needle,
                                   const vision::NeedleModel& needle = {}) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double alpha = (35 + 10 * u(rng)) * M_PI / 180, az = M_PI * u(rng);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), dir(std::cos(az), std::sin(az), 0);
  const Eigen::Vector3d x_d = std::cos(alpha) * z + std::sin(alpha) * dir;
  const Eigen::Vector3d e1 = -std::sin(alpha) * z + std::cos(alpha) * dir, e2 = x_d.cross(e1);
  const double psi = (M_PI / 3) * u(rng);
  const Eigen::Vector3d y_d = -(std::cos(psi) * e1 + std::sin(psi) * e2);
  Eigen::Matrix3d R;
  R << x_d, y_d, x_d.cross(y_d);
  NeedleCase c;
  c.T_l_d = geom::makePose(R, Eigen::Vector3d(0.01 * u(rng), 0.03 + 0.01 * u(rng), 0.45 + 0.01 * u(rng)));
  c.has_needle = with_needle;
  const vision::NeedleSearchRange range;
  c.offset = {range.tx * u(rng), range.rx * u(rng), range.ry * u(rng), range.rz * u(rng)};
  std::optional<sim::HeldNeedle> held;
  if (with_needle) {
    c.T_d_n = vision::T_d_n(needle, c.offset);
    held = sim::HeldNeedle{needle, c.T_d_n};
  }
  sim::addDriver(c.scene, defaultCell(), 0, c.T_l_d, held);
  return c;
}

}  // namespace stentsew::test
