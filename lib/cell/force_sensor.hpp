#pragma once
// The force/torque sensor between robot C's flange and the mandrel adaptor, in its sensing
// frame f (cell file: force_sensor.T_ee_f). Gravity of the mandrel is compensated by the
// driver (a tared reading). Units: N, N m, s.
#include <Eigen/Core>

#include "cell/fault.hpp"

namespace stentsew::cell {

struct Wrench {
  double t = 0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

class ForceSensor {
 public:
  virtual ~ForceSensor() = default;
  virtual Status read(Wrench& out) = 0;
};

}  // namespace stentsew::cell
