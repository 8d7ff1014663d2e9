#pragma once
// cell::NeedleDriver of a simulated motorised needle driver (SimWorld's jaws). state()
// reports the jaw encoder: Closing until the jaws stop (on the needle's wire or fully
// closed), then Closed; Opening until fully open, then Open. Unresponsive windows
// (SimWorld::faults()) block for driver_timeout and return Timeout.
#include <memory>

#include "cell/needle_driver.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

class SimNeedleDriver : public cell::NeedleDriver {
 public:
  SimNeedleDriver(std::shared_ptr<SimWorld> world, int index);
  const std::string& name() const override { return name_; }
  cell::Status open() override;
  cell::Status close() override;
  cell::Status state(cell::JawState& out) override;

 private:
  bool unresponsive(cell::Status& status);
  std::shared_ptr<SimWorld> world_;
  int index_;
  std::string name_, device_;
};

}  // namespace stentsew::sim
