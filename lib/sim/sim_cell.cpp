#include "sim/sim_cell.hpp"

#include "sim/sim_arm_driver.hpp"
#include "sim/sim_clock.hpp"
#include "sim/sim_force_sensor.hpp"
#include "sim/sim_needle_driver.hpp"

namespace stentsew::sim {

SimCell makeSimCell(const cell::CellConfig& cell, const SimNoise& noise,
                    const design::DesignTruth& truth, unsigned seed, const SimOptions& options) {
  SimCell s;
  s.world = std::make_shared<SimWorld>(cell, noise, truth, seed, options);
  for (int i = 0; i < 3; ++i) s.drivers.arms[i] = std::make_unique<SimArmDriver>(s.world, i);
  for (int i = 0; i < 2; ++i)
    s.drivers.needle_drivers[i] = std::make_unique<SimNeedleDriver>(s.world, i);
  s.drivers.force_sensor = std::make_unique<SimForceSensor>(s.world);
  s.drivers.clock = std::make_unique<SimClock>(s.world);
  return s;
}

}  // namespace stentsew::sim
