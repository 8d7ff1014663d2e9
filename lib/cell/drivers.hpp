#pragma once
// Everything the executor may touch on a cell, behind interfaces (arm_driver.hpp,
// needle_driver.hpp, force_sensor.hpp, camera_driver.hpp, clock.hpp). A simulated cell
// (lib/sim) and real hardware drivers both produce a Drivers; the executor depends on this
// header only, never on how the drivers are made.
#include <array>
#include <memory>

#include "cell/arm_driver.hpp"
#include "cell/camera_driver.hpp"
#include "cell/clock.hpp"
#include "cell/force_sensor.hpp"
#include "cell/needle_driver.hpp"

namespace stentsew::cell {

struct Drivers {
  std::array<std::unique_ptr<ArmDriver>, 3> arms;                  // A, B, C
  std::array<std::unique_ptr<NeedleDriver>, 2> needle_drivers;     // A, B
  std::unique_ptr<ForceSensor> force_sensor;
  std::unique_ptr<CameraDriver> camera;
  std::unique_ptr<Clock> clock;

  ArmDriver& arm(char name) const { return *arms.at(index(name, 3)); }
  NeedleDriver& needleDriver(char name) const { return *needle_drivers.at(index(name, 2)); }

 private:
  static std::size_t index(char name, std::size_t n);
};

}  // namespace stentsew::cell
