#include "sim/sim_force_sensor.hpp"

#include <random>

namespace stentsew::sim {

cell::Status SimForceSensor::read(cell::Wrench& out) {
  SimWorld& w = *world_;
  if (w.faults().force_unresponsive.active(w.time())) {
    w.advanceTo(w.time() + w.options().driver_timeout);
    return cell::Status::failure(cell::FaultKind::Timeout, "force sensor", "no reading");
  }
  out = w.sensorWrench();
  std::normal_distribution<double> f(0.0, 1.0);
  for (int k = 0; k < 3; ++k) out.force[k] += w.noise().force_sigma * f(w.sensorRng());
  for (int k = 0; k < 3; ++k) out.torque[k] += w.noise().torque_sigma * f(w.sensorRng());
  if (w.faults().force_spike.active(w.time())) out.force += w.faults().spike_force;
  const double range = w.cell().force_sensor.range;
  if (range > 0) out.force = out.force.cwiseMax(-range).cwiseMin(range);
  return cell::Status::success();
}

}  // namespace stentsew::sim
