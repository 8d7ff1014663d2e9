#pragma once
// A rigid body carrying square fiducial markers (the octagonal mandrel adaptor, the
// pentagonal needle-driver adaptors). Shared by the detector, the renderer and the sim.
//
// Marker frame (OpenCV aruco's): origin at the marker centre, z out of the marker face,
// corners (-L/2, L/2, 0), (L/2, L/2, 0), (L/2, -L/2, 0), (-L/2, -L/2, 0) for the marker
// image's top-left, top-right, bottom-right, bottom-left; L the black border's edge.
//
// Prism adaptor frame a: origin at the prism's centre, z its axis (the flange axis). Face i
// (i = 0..faces-1) has outward normal (cos a_i, sin a_i, 0), a_i = i * 2 pi / faces; its
// marker is centred on the face (at z = 0, at distance across_flats / 2 from the axis) with
// marker z = the face normal, marker y = +z_a (the marker image's "up" points along the
// axis), marker x = y cross z.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "geom/pose.hpp"

namespace stentsew::vision {

struct BodyMarker {
  int id = -1;
  double length = 0;    // m, L
  geom::Pose T_b_mk;    // marker frame in the body frame
  // The four corners in the body frame, in OpenCV order (TL, TR, BR, BL).
  std::array<Eigen::Vector3d, 4> corners() const;
};

struct MarkerBody {
  std::string name;        // e.g. "mandrel_adaptor", "driver_A"
  std::string dictionary;  // OpenCV predefined dictionary name, e.g. DICT_4X4_50
  std::vector<BodyMarker> markers;
  const BodyMarker* find(int id) const;  // nullptr when the id is not on this body
};

// The corners of a marker of edge L in its own frame, OpenCV order.
std::array<Eigen::Vector3d, 4> markerCorners(double length);

// A regular prism with one marker per face (precondition: faces >= 3, ids.size() == faces,
// 0 < marker_length < face width). Frame a as above.
MarkerBody prismMarkerBody(std::string name, std::string dictionary, int faces,
                           double across_flats, const std::vector<int>& ids,
                           double marker_length);

}  // namespace stentsew::vision
