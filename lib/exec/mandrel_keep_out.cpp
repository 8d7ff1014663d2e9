#include "exec/mandrel_keep_out.hpp"

#include <algorithm>
#include <cmath>

namespace stentsew::exec {

std::vector<geom::Cylinder> mandrelKeepOut(const program::Program& prog, const cell::PrismAdaptor& adaptor,
                                           const geom::Pose& T_m_a) {
  std::vector<geom::Cylinder> out;
  const program::Program::MandrelBody& body = prog.mandrel;
  if (body.known) {
    const double r = body.outer_diameter / 2;
    std::vector<Eigen::Vector3d> c;  // the centreline without repeated points
    for (const Eigen::Vector3d& p : body.centreline)
      if (c.empty() || (p - c.back()).norm() > 1e-9) c.push_back(p);
    if (c.size() >= 2) {
      // Each span reaches past an inner joint by r tan(turn / 2): the two spans' ends then
      // overlap on the bend's outside, where flat ends would leave a wedge open.
      const auto reach = [&](std::size_t j) {
        if (j == 0 || j + 1 == c.size()) return 0.0;
        const Eigen::Vector3d u = (c[j] - c[j - 1]).normalized(), v = (c[j + 1] - c[j]).normalized();
        const double turn = std::acos(std::clamp(u.dot(v), -1.0, 1.0));
        return r * std::tan(std::min(turn, M_PI / 3) / 2);
      };
      for (std::size_t i = 1; i < c.size(); ++i) {
        const Eigen::Vector3d u = (c[i] - c[i - 1]).normalized();
        out.push_back({c[i - 1] - reach(i - 1) * u, c[i] + reach(i) * u, r});
      }
    } else {
      out.push_back({body.point, body.point + body.length * body.direction, r});
    }
  } else if (!prog.stitches.empty()) {
    // From the adaptor's near end (the mandrel between it and the slots).
    double z_lo = (T_m_a * Eigen::Vector3d(0, 0, adaptor.length / 2)).z(), z_hi = -INFINITY, r = 0;
    for (const program::Stitch& st : prog.stitches) {
      const Eigen::Vector3d o = st.T_m_s.translation();
      z_lo = std::min(z_lo, o.z()), z_hi = std::max(z_hi, o.z());
      r = std::max(r, std::hypot(o.x(), o.y()));
    }
    if (z_hi > z_lo) out.push_back({Eigen::Vector3d(0, 0, z_lo), Eigen::Vector3d(0, 0, z_hi), r});
  }
  if (adaptor.faces >= 3 && adaptor.across_flats > 0) {
    const double r = adaptor.across_flats / 2 / std::cos(M_PI / adaptor.faces);
    out.push_back({T_m_a * Eigen::Vector3d(0, 0, -adaptor.length / 2), T_m_a * Eigen::Vector3d(0, 0, adaptor.length / 2), r});
  }
  return out;
}

}  // namespace stentsew::exec
