#pragma once
// The cell's marker-carrying rigid bodies (vision::MarkerBody) built from its adaptors:
// "mandrel_adaptor" (on C), "driver_A", "driver_B". Body frame = the adaptor frame a
// (marker_body.hpp's prism frame), so T_ee_b = adaptor.T_ee_adaptor.
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "vision/marker_body.hpp"

namespace stentsew::cell {

vision::MarkerBody markerBody(const PrismAdaptor& adaptor, const std::string& name);
// Mandrel adaptor first, then drivers A and B.
std::vector<vision::MarkerBody> markerBodies(const CellConfig& cell);
// The needle driver's jaw frame d in its adaptor's frame: inverse(T_ee_adaptor) * T_ee_d,
// so T_c_d = T_c_adaptor * T_adaptor_d (driver 0 = A, 1 = B).
geom::Pose T_adaptor_d(const NeedleDriverConfig& driver);

}  // namespace stentsew::cell
