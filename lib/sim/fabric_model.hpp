#pragma once
// The graft fabric on the mandrel and what lies under it, from a design's ground truth
// (design/mandrel.hpp), in the mandrel frame m (axis +z, z in [0, length]; metres).
//
// The fabric lies on the nominal outer surface r = R(z) (the design's piecewise-linear
// profile; its thickness, ~0.1 mm, is neglected), spanning the slots (rectangular
// through-holes, frame s: x the stitch direction across the wire, y along the wire, z the
// outward normal; |a| <= l/2, |b| <= w/2). The stent wire (radius wire_diameter / 2) lies
// on the fabric, pressing it into its groove: near every slot it is kept as the design's
// polyline (resampled to >= 0.25 mm segments within `wire_window` of the slot centre) moved
// radially onto the fabric, centreline at r = R(z) + wire radius (over the slot's hole
// there is no groove; the fabric's depression under the wire is not modelled). So the
// needle, below the fabric, passes under the wire, and touches it only where it pierces
// within ~ wire radius + needle radius of it.
// Below the fabric the mandrel wall (R(z) - wall <= r <= R(z)) is solid except in the
// slots.
#include <Eigen/Core>
#include <vector>

#include "design/mandrel.hpp"
#include "geom/pose.hpp"

namespace stentsew::sim {

struct SlotSite {
  int id = -1;
  int ring = -1;
  geom::Pose T_m_s;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  // m, [l along x, w along y]
  std::vector<Eigen::Vector3d> wire;              // m, wire centreline near the slot
  double wire_radius = 0;                          // m
};

class FabricModel {
 public:
  // Precondition: the truth has a profile of >= 2 points and its rings' wire polylines.
  explicit FabricModel(const design::DesignTruth& truth, double wire_window = 0.006);

  double length() const { return length_; }
  double wall() const { return wall_; }
  double radius(double z) const;  // R(z), z clamped to [0, length]
  // r - R(z): > 0 above the fabric, < 0 below (radial, so for a taper of slope k it is the
  // normal distance times sqrt(1 + k^2)); +inf beyond the mandrel's ends.
  double height(const Eigen::Vector3d& p_m) const;
  // Inside the mandrel's solid wall (not in a slot's hole).
  bool inWall(const Eigen::Vector3d& p_m) const;

  const std::vector<SlotSite>& slots() const { return slots_; }
  int slotIndex(int id) const;  // -1 when no slot has this id
  // The slot whose centre is nearest to p (index into slots()), its distance in *distance.
  int nearestSlot(const Eigen::Vector3d& p_m, double* distance = nullptr) const;
  // p inside slot i's hole prism (|a| <= l/2, |b| <= w/2, any depth).
  bool inSlotHole(int i, const Eigen::Vector3d& p_m) const;
  // Slot coordinates (a, b) of p in slot i's frame.
  Eigen::Vector2d slotCoordinates(int i, const Eigen::Vector3d& p_m) const;
  // Distance from p to slot i's wire centreline, and which side of the wire p lies on
  // (+1 / -1: sign of (p - w) . (n x t) at the nearest wire point w, t the polyline's
  // direction, n the radial outward direction; the same for all points on one side).
  double wireDistance(int i, const Eigen::Vector3d& p_m) const;
  int wireSide(int i, const Eigen::Vector3d& p_m) const;
  // Smallest distance between a polyline (e.g. the needle's arc samples) and slot i's wire
  // centreline.
  double wireDistance(int i, const std::vector<Eigen::Vector3d>& polyline_m) const;
  // Distance between two points on the fabric measured along it: the developed cylinder
  // of the mean radius, sqrt((R dtheta)^2 + dz^2).
  double surfaceDistance(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m) const;

 private:
  double length_ = 0, wall_ = 0;
  std::vector<double> profile_z_, profile_r_;
  std::vector<SlotSite> slots_;
};

// Smallest distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision
// Detection, 5.1.9).
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

}  // namespace stentsew::sim
