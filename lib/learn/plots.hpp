#pragma once
// SVG figures of a learned primitive in the manner of the paper's Fig. 8: per dimension
// (x, y, z in mm; rx, ry, rz in degrees, the rotation vector about the primitive's mean
// orientation) the aligned demonstrations, the GMR mean and its 2-sigma band over time,
// plus a strip with the speed ratio R and the spreads along the primitive. Pure text
// generation; the caller writes the file.
#include <string>
#include <vector>

#include "learn/primitive.hpp"

namespace stentsew::learn {

// `demos` may be empty (only the GMR mean and band are drawn).
std::string primitivePlotSvg(const Primitive& primitive, const std::vector<AlignedDemo>& demos);

// GMR mean of step k in the GMM's coordinates [x, y, z, rx, ry, rz] (m, rad about R_mean).
geom::Vector6d meanCoordinates(const Primitive& primitive, std::size_t k);

}  // namespace stentsew::learn
