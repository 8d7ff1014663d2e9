#include "vision/marker_body.hpp"

#include <cmath>
#include <stdexcept>

namespace stentsew::vision {

std::array<Eigen::Vector3d, 4> markerCorners(double L) {
  const double h = L / 2;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

std::array<Eigen::Vector3d, 4> BodyMarker::corners() const {
  std::array<Eigen::Vector3d, 4> c = markerCorners(length);
  for (auto& p : c) p = T_b_mk * p;
  return c;
}

const BodyMarker* MarkerBody::find(int id) const {
  for (const BodyMarker& m : markers)
    if (m.id == id) return &m;
  return nullptr;
}

MarkerBody prismMarkerBody(std::string name, std::string dictionary, int faces,
                           double across_flats, const std::vector<int>& ids,
                           double marker_length) {
  const double face_width = across_flats * std::tan(M_PI / faces);
  if (faces < 3 || static_cast<int>(ids.size()) != faces || !(marker_length > 0) ||
      marker_length >= face_width)
    throw std::invalid_argument("prismMarkerBody: needs faces >= 3, one id per face and "
                                "0 < marker length < face width");
  MarkerBody body{std::move(name), std::move(dictionary), {}};
  for (int i = 0; i < faces; ++i) {
    const double a = 2 * M_PI * i / faces;
    const Eigen::Vector3d z(std::cos(a), std::sin(a), 0), y = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d R;
    R << y.cross(z), y, z;
    body.markers.push_back({ids[i], marker_length, geom::makePose(R, 0.5 * across_flats * z)});
  }
  return body;
}

}  // namespace stentsew::vision
