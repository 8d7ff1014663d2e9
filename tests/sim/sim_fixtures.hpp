#pragma once
// Shared fixtures of the lib/sim tests: an analytic design truth (a straight mandrel with
// one Z-stent ring and slots at its apices, built here from the design/1 definitions, not
// by lib/design), the default cell file, and a needle pose sweeping along its own circle.
#include <cmath>
#include <string>

#include "cell/io.hpp"
#include "design/mandrel.hpp"
#include "geom/pose.hpp"
#include "robot/ik.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::sim::test {

struct RingGeometry {
  double R = 0.022;           // m, outer radius (design A)
  double length = 0.09, wall = 0.003;
  double z = 0.045;           // ring centre line
  int peaks = 5;
  double amplitude = 0.016;   // peak to peak
  double phase = 0.0;
  double wire_diameter = 0.0005, groove_depth = 0.0004;
  double theta(int apex) const { return phase + M_PI * apex / peaks; }
  double zApex(int apex) const { return z + amplitude / 2 * std::cos(peaks * (theta(apex) - phase)); }
};

// Slots (10 x 2 mm) at every apex; slot id = apex index. Frame: z = e_r, x = e_z (the wire
// runs along e_theta at an apex), y = z x x = -e_theta, origin on the surface r = R.
inline design::DesignTruth analyticTruth(const RingGeometry& g = {}) {
  design::DesignTruth t;
  t.name = "analytic";
  t.mandrel.length = g.length;
  t.mandrel.wall = g.wall;
  t.mandrel.profile = {{0.0, 2 * g.R}, {g.length, 2 * g.R}};
  design::TruthRing ring;
  ring.spec.z = g.z;
  ring.spec.peaks = g.peaks;
  ring.spec.amplitude = g.amplitude;
  ring.spec.phase = g.phase;
  ring.spec.wire_diameter = g.wire_diameter;
  ring.spec.groove_depth = g.groove_depth;
  const double rw = g.R - g.groove_depth + g.wire_diameter / 2;
  const int n = 1440;
  for (int k = 0; k < n; ++k) {
    const double th = g.phase + 2 * M_PI * k / n;
    ring.wire_m.emplace_back(rw * std::cos(th), rw * std::sin(th),
                             g.z + g.amplitude / 2 * std::cos(g.peaks * (th - g.phase)));
  }
  t.rings.push_back(ring);
  for (int a = 0; a < 2 * g.peaks; ++a) {
    design::TruthSlot s;
    s.id = a;
    s.ring = 0;
    s.kind = design::TruthSlot::Peak;
    const double th = g.theta(a);
    const Eigen::Vector3d er(std::cos(th), std::sin(th), 0), ez = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d R;
    R.col(0) = ez;
    R.col(2) = er;
    R.col(1) = er.cross(ez);
    s.T_m_s = geom::makePose(R, g.R * er + g.zApex(a) * ez);
    s.size = Eigen::Vector2d(0.010, 0.002);
    t.slots.push_back(s);
    t.sequence.push_back(a);
  }
  return t;
}

inline std::string defaultCellFile() {
  return std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml";
}

// A needle of radius r whose circle lies in the slot's x-z plane shifted by b along y_s,
// centred at (a0, b, h) in s. Directions on the circle are u(t) = cos t (-z_s) + sin t x_s
// (t = 0 straight down, t = +pi/2 ahead along +x_s); the tip sits at t = psi and the swage
// at psi - arc, so increasing psi drives the tip forward through the bottom of the circle
// (z_n = -y_s, the needle's piercing direction). With h < r the tip crosses the plane
// z_s = 0 at a = a0 -+ sqrt(r^2 - h^2).
inline geom::Pose T_s_n_sweep(double a0, double b, double h, double psi, double arc) {
  const Eigen::Vector3d xs = Eigen::Vector3d::UnitX(), zs = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R0;
  R0.col(0) = -zs;
  R0.col(1) = xs;
  R0.col(2) = (-zs).cross(xs);
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(psi - arc, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return geom::makePose(R0 * Rz, Eigen::Vector3d(a0, b, h));
}

// Driver B within reach of the needle A holds at home: the sewing arms' bases 0.62 m either
// side of the centre.
inline void placeForHandover(cell::CellConfig& cell) {
  cell.arms[0].T_w_base.translation().y() = -0.62;
  cell.arms[1].T_w_base.translation().y() = 0.62;
}

// B's joints putting its jaw frame d at T_w_d (IK from its home, 32 starts).
inline robot::IkResult driverBJointsAt(const cell::CellConfig& cell, const geom::Pose& T_w_d) {
  robot::IkOptions options;
  options.max_starts = 32;
  return robot::solveIk(cell.arms[1].model,
                        cell.arms[1].T_w_base.inverse() * T_w_d * cell.needle_drivers[1].T_ee_d.inverse(),
                        cell.arms[1].q_home, options);
}

}  // namespace stentsew::sim::test
