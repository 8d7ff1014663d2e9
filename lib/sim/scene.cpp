#include "sim/scene.hpp"

#include <stdexcept>

namespace stentsew::sim {

void addDriver(Scene& scene, const cell::CellConfig& cell, int index, const geom::Pose& T_r_d,
               std::optional<HeldNeedle> needle, double open_gap) {
  if (index < 0 || index > 1) throw std::invalid_argument("addDriver: index must be 0 or 1");
  const cell::NeedleDriverConfig& nd = cell.needle_drivers[index];
  const std::string name = index == 0 ? "A" : "B";
  const geom::Pose T_r_ee = T_r_d * nd.T_ee_d.inverse();
  const geom::Pose T_r_a = T_r_ee * nd.adaptor.T_ee_adaptor;
  scene.adaptors.push_back(adaptorItem(nd.adaptor, "driver_" + name, T_r_a));
  DriverItem d;
  d.name = name;
  d.T_r_d = T_r_d;
  d.opening = needle ? needle->model.wire_diameter : open_gap;
  // The shaft reaches from the jaws' back end to the adaptor's front face.
  const double jaws_back = d.jaws.jaw_length - d.jaws.tip_overhang;
  const double to_adaptor = (T_r_d.inverse() * T_r_a).translation().norm();
  d.shaft_length = std::max(0.0, to_adaptor - jaws_back - nd.adaptor.length / 2);
  d.needle = std::move(needle);
  scene.drivers.push_back(std::move(d));
}

void addMandrelOnFlange(Scene& scene, const cell::CellConfig& cell, const geom::Pose& T_r_ee,
                        MandrelItem mandrel) {
  scene.adaptors.push_back(adaptorItem(cell.mandrel_adaptor, "mandrel_adaptor",
                                       T_r_ee * cell.mandrel_adaptor.T_ee_adaptor));
  mandrel.T_r_m = T_r_ee * cell.T_ee_m;
  scene.mandrels.push_back(mandrel);
}

}  // namespace stentsew::sim
