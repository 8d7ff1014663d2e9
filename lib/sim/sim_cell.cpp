#include "sim/sim_cell.hpp"

#include "sim/sim_arm_driver.hpp"
#include "sim/sim_camera.hpp"
#include "sim/sim_clock.hpp"
#include "sim/sim_force_sensor.hpp"
#include "sim/sim_needle_driver.hpp"

namespace stentsew::sim {

SimCell makeSimCell(const cell::CellConfig& cell, const SimNoise& noise,
                    const design::DesignTruth& truth, unsigned seed, const SimOptions& options,
                    const std::optional<vision::StereoCamera>& camera,
                    const SimCameraOptions& camera_options) {
  SimCell s;
  s.world = std::make_shared<SimWorld>(cell, noise, truth, seed, options);
  for (int i = 0; i < 3; ++i) s.drivers.arms[i] = std::make_unique<SimArmDriver>(s.world, i);
  for (int i = 0; i < 2; ++i)
    s.drivers.needle_drivers[i] = std::make_unique<SimNeedleDriver>(s.world, i);
  s.drivers.force_sensor = std::make_unique<SimForceSensor>(s.world);
  s.drivers.clock = std::make_unique<SimClock>(s.world);
  if (camera) s.drivers.camera = std::make_unique<SimCamera>(s.world, *camera, camera_options);
  return s;
}

}  // namespace stentsew::sim
