#pragma once
// Rendered scenes for the tracker's tests and benchmark: the cell's three marker adaptors
// (the octagonal mandrel adaptor and the two pentagonal driver adaptors of
// share/cell/default.yaml) in front of the cell's camera (640 x 480, f = 1000 px) at its
// working distance (0.45 m), each with its axis along the image's vertical and one face
// turned towards the camera, moving smoothly. Frames: c the camera, a an adaptor.
#include <cmath>
#include <string>
#include <vector>

#include "cell/io.hpp"
#include "geom/so3.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"
#include "vision/camera_model.hpp"
#include "vision/marker_body.hpp"

namespace stentsew::vision::test {

inline const cell::CellConfig& defaultCell() {
  static const cell::CellConfig cfg =
      cell::readCellConfig(std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml");
  return cfg;
}

inline CameraModel cellCamera() {
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 1000, 0, 319.5, 0, 1000, 239.5, 0, 0, 1;
  cam.distortion = Eigen::VectorXd::Zero(5);
  return cam;
}

// Face `face` of a prism with `faces` faces towards the camera (a fractional face: between
// two faces), the prism's axis z_a along -y_c (image up), at p_c.
inline geom::Pose faceTowardsCamera(int faces, double face, const Eigen::Vector3d& p_c) {
  Eigen::Matrix3d R_c_a0;  // face 0 towards the camera: x_a = -z_c, y_a = x_c, z_a = -y_c
  R_c_a0.col(0) = -Eigen::Vector3d::UnitZ();
  R_c_a0.col(1) = Eigen::Vector3d::UnitX();
  R_c_a0.col(2) = -Eigen::Vector3d::UnitY();
  const double a = 2 * M_PI * face / faces;
  return geom::makePose(R_c_a0 * Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitZ()).toRotationMatrix(), p_c);
}

// A smooth motion: constant linear velocity v (m/s, in c) and angular velocity w (rad/s,
// in c, about the body's centre) from T_c_a(0).
struct AdaptorMotion {
  std::string name;
  geom::Pose T0 = geom::Pose::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  geom::Pose at(double t) const {
    return geom::makePose(geom::expSO3(w * t) * T0.rotation(), T0.translation() + v * t);
  }
};

// The three adaptors at 0.45 m: the mandrel adaptor in the middle (one face towards the
// camera, its neighbours at 45 deg), driver A left and driver B right (turned so that two
// faces are seen, as the pentagonal adaptors are meant to be), with realistic speeds (default 20 mm/s and 20 deg/s, in differing directions).
inline std::vector<AdaptorMotion> cellMotions(double speed = 0.02, double rate = 20 * M_PI / 180) {
  std::vector<AdaptorMotion> m(3);
  m[0] = {"mandrel_adaptor", faceTowardsCamera(8, 0, {0.0, 0.0, 0.45}),
          speed * Eigen::Vector3d(0.8, 0.6, 0.0),
          rate * Eigen::Vector3d(0.2, 0.97, 0.1).normalized()};
  m[1] = {"driver_A", faceTowardsCamera(5, 0.5, {-0.085, 0.01, 0.44}),
          speed * Eigen::Vector3d(-0.6, 0.0, 0.8),
          rate * Eigen::Vector3d(0.3, -0.95, 0.0).normalized()};
  m[2] = {"driver_B", faceTowardsCamera(5, -0.3, {0.085, -0.01, 0.46}),
          speed * Eigen::Vector3d(0.0, -0.8, -0.6),
          rate * Eigen::Vector3d(-0.1, 0.9, 0.3).normalized()};
  return m;
}

inline std::vector<MarkerBody> cellBodies() {
  const cell::CellConfig& cfg = defaultCell();
  std::vector<MarkerBody> bodies;
  bodies.push_back(sim::adaptorItem(cfg.mandrel_adaptor, "mandrel_adaptor", geom::Pose::Identity()).body);
  bodies.push_back(sim::adaptorItem(cfg.needle_drivers[0].adaptor, "driver_A", geom::Pose::Identity()).body);
  bodies.push_back(sim::adaptorItem(cfg.needle_drivers[1].adaptor, "driver_B", geom::Pose::Identity()).body);
  return bodies;
}

// The scene at time t with the adaptors in the camera frame (reference frame r = c).
inline sim::Scene sceneAt(const std::vector<AdaptorMotion>& motions, double t) {
  const cell::CellConfig& cfg = defaultCell();
  sim::Scene scene;
  for (const AdaptorMotion& m : motions) {
    const cell::PrismAdaptor& a = m.name == "mandrel_adaptor" ? cfg.mandrel_adaptor
                                  : m.name == "driver_A"      ? cfg.needle_drivers[0].adaptor
                                                              : cfg.needle_drivers[1].adaptor;
    scene.adaptors.push_back(sim::adaptorItem(a, m.name, m.at(t)));
  }
  return scene;
}

}  // namespace stentsew::vision::test
