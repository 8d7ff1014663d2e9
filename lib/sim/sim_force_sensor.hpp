#pragma once
// cell::ForceSensor of the simulated OptoForce sensor between robot C's flange and the
// mandrel adaptor: the tared wrench the thread applies to the mandrel (SimWorld::
// sensorWrench), in the sensing frame f, plus white Gaussian noise (SimNoise force_sigma,
// torque_sigma per axis), plus an injected spike during faults().force_spike; Timeout
// (after driver_timeout) while faults().force_unresponsive. Readings saturate at the
// rated range.
#include <memory>

#include "cell/force_sensor.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

class SimForceSensor : public cell::ForceSensor {
 public:
  explicit SimForceSensor(std::shared_ptr<SimWorld> world) : world_(std::move(world)) {}
  cell::Status read(cell::Wrench& out) override;

 private:
  std::shared_ptr<SimWorld> world_;
};

}  // namespace stentsew::sim
