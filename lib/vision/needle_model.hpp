#pragma once
// The curved suture needle and how a needle driver's jaws hold it. Shared by the needle
// detector, the renderer, the demonstration synthesiser and the simulated cell.
//
// Needle frame n: origin at the centre of the needle's circle, the arc in the n x-y plane:
//   p(phi) = radius * (cos phi, sin phi, 0),  phi in [0, arc]
// with the swage (tail, where the thread is attached) at phi = 0 and the tip at phi = arc.
// Piercing turns the needle about +z_n (phi increasing leads: the tip goes first).
//
// Jaw frame d of a needle driver: origin at the grip point, midway between the closed jaw
// faces; x along the jaws towards their tips (the driver's long axis), y the direction in
// which the jaws close (normal to the jaw faces), z = x cross y (along the jaw faces,
// across the jaws). The jaws reach from x = -jaw_length + tip_overhang to x = tip_overhang.
//
// Nominal grip: the wire crosses the jaws along z_d at the point phi = grip_angle, the
// needle's plane perpendicular to the jaws (z_n = x_d), the circle's centre on -y_d:
//   T_d_n_nominal: R = [n_x n_y n_z] with n_x = cos(g) y_d - sin(g) z_d,
//   n_y = sin(g) y_d + cos(g) z_d, n_z = x_d; origin -radius * y_d.
//
// A held needle deviates from the nominal grip by a NeedleOffset (the paper's Fig. 7 4-D
// search space): T_d_n = Trans(tx * x_d) * Rx(rx) * Ry(ry) * Rz(rz) * T_d_n_nominal, rotations
// about d's axes through d's origin, applied z first. Units: m, rad.
#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "geom/pose.hpp"

namespace stentsew::vision {

struct NeedleModel {
  double radius = 0.004;          // m: a 1/2-circle needle of 8 mm diameter
  double arc = M_PI;              // rad: 1/2 circle
  double wire_diameter = 0.0004;  // m: 0.4 mm, a typical 8 mm taper-point needle
  double grip_angle = M_PI / 3;   // rad from the swage where the jaws hold it nominally

  // `count` points evenly along the arc, swage first, tip last, in frame n (count >= 2).
  std::vector<Eigen::Vector3d> arcPoints(int count) const;
  Eigen::Vector3d point(double phi) const;    // in n
  Eigen::Vector3d tangent(double phi) const;  // unit, direction of increasing phi, in n
  Eigen::Vector3d tip() const { return point(arc); }
  Eigen::Vector3d swage() const { return point(0); }
  geom::Pose T_d_n_nominal() const;
};

// The needle driver jaws' geometry, in d (for rendering and for the detector's region of
// interest). Each jaw is a box: length along x, width along z, thickness along y.
struct JawModel {
  double jaw_length = 0.012;     // m
  double tip_overhang = 0.0015;  // m: the jaws' tips are this far beyond the grip point
  double jaw_width = 0.0022;     // m, along z
  double jaw_thickness = 0.0012; // m, along y, each jaw
  double shaft_radius = 0.0028;  // m: the driver body behind the jaws (a cylinder along -x)
};

// Deviation of the held needle from the nominal grip (see the header comment).
struct NeedleOffset {
  double tx = 0, rx = 0, ry = 0, rz = 0;  // m, rad
};

// The detector's search box: centre +- the half-widths per parameter (m, rad). The default
// is the paper's search range (Fig. 7) about the nominal grip: +-5 mm along the jaws,
// +-10, +-60, +-30 deg; a narrow box about an expected grip searches near it only.
struct NeedleSearchRange {
  double tx = 0.005;
  double rx = 10 * M_PI / 180, ry = 60 * M_PI / 180, rz = 30 * M_PI / 180;
  NeedleOffset centre;
  // Within the box; its faces included to within rounding (at(+-1, ...) lies on them).
  bool contains(const NeedleOffset& o) const {
    const auto in = [](double v, double c, double h) { return std::abs(v - c) <= h * (1 + 1e-12) + 1e-15; };
    return in(o.tx, centre.tx, tx) && in(o.rx, centre.rx, rx) && in(o.ry, centre.ry, ry) && in(o.rz, centre.rz, rz);
  }
  // centre + u * half-width for u in [-1, 1]^4.
  NeedleOffset at(double u_tx, double u_rx, double u_ry, double u_rz) const {
    return {centre.tx + u_tx * tx, centre.rx + u_rx * rx, centre.ry + u_ry * ry, centre.rz + u_rz * rz};
  }
};

geom::Pose offsetPose(const NeedleOffset& o);  // Trans(tx x) Rx Ry Rz
geom::Pose T_d_n(const NeedleModel& needle, const NeedleOffset& o);
// The offset of a given T_d_n relative to the nominal grip (inverse of T_d_n(); exact when
// the pose is of that form; otherwise the translation's x and the rotation's xyz angles).
NeedleOffset needleOffset(const NeedleModel& needle, const geom::Pose& T_d_n);

// A held needle compared with an expected grip, both T_d_n: the slide of the wire through
// the jaws along its own arc (the rotation about z_n through the circle's centre, which
// moves the grip point along the wire but not the needle's circle), and what is left of
// the deviation once that slide is undone. slide in (-pi, pi], +: the needle turned
// tip-first (as in piercing) relative to the expected grip.
struct GripDeviation {
  double slide = 0;          // rad about z_n
  geom::PoseError residual;  // between T_d_n * Rz(-slide) and the expected grip
};
GripDeviation gripDeviation(const geom::Pose& T_d_n, const geom::Pose& T_d_n_expected);

// Closing a driver's jaws on the needle (the model the simulator and the executor share):
// the wire's point nearest to the jaws' axis x_d within their length (x in
// [tip_overhang - jaw_length, tip_overhang]) is found (arc samples, then a golden-section
// refinement); the jaws centre it (y -> 0) and lay the wire flat across their faces (its
// tangent turned into the x-z plane about that point). p_d: that point before seating, in d;
// T_d_n_seated: the grip after. nullopt when no point of the arc lies within the jaws'
// length. Whether the point is close enough to be captured is the caller's decision.
struct JawClosure {
  double phi = 0;
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();
  geom::Pose T_d_n_seated = geom::Pose::Identity();
};
std::optional<JawClosure> closeJaws(const NeedleModel& needle, const JawModel& jaws, const geom::Pose& T_d_n,
                                    int samples = 181);

}  // namespace stentsew::vision
