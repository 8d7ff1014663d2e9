#include "cell/marker_bodies.hpp"

namespace stentsew::cell {

vision::MarkerBody markerBody(const PrismAdaptor& adaptor, const std::string& name) {
  return vision::prismMarkerBody(name, adaptor.markers.dictionary, adaptor.faces, adaptor.across_flats,
                                 adaptor.markers.ids, adaptor.markers.size);
}

std::vector<vision::MarkerBody> markerBodies(const CellConfig& cell) {
  return {markerBody(cell.mandrel_adaptor, "mandrel_adaptor"),
          markerBody(cell.needle_drivers[0].adaptor, "driver_A"),
          markerBody(cell.needle_drivers[1].adaptor, "driver_B")};
}

geom::Pose T_adaptor_d(const NeedleDriverConfig& driver) {
  return driver.adaptor.T_ee_adaptor.inverse() * driver.T_ee_d;
}

}  // namespace stentsew::cell
