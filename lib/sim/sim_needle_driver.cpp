#include "sim/sim_needle_driver.hpp"

namespace stentsew::sim {

SimNeedleDriver::SimNeedleDriver(std::shared_ptr<SimWorld> world, int index)
    : world_(std::move(world)), index_(index), name_(std::string(1, char('A' + index))),
      device_("needle driver " + name_) {}

bool SimNeedleDriver::unresponsive(cell::Status& status) {
  if (!world_->faults().needle_driver_unresponsive[index_].active(world_->time())) return false;
  world_->advanceTo(world_->time() + world_->options().driver_timeout);
  status = cell::Status::failure(cell::FaultKind::Timeout, device_, "no answer from the motor");
  return true;
}

cell::Status SimNeedleDriver::open() {
  cell::Status s;
  if (!unresponsive(s)) world_->openJaw(index_);
  return s;
}

cell::Status SimNeedleDriver::close() {
  cell::Status s;
  if (!unresponsive(s)) world_->closeJaw(index_);
  return s;
}

cell::Status SimNeedleDriver::state(cell::JawState& out) {
  cell::Status s;
  if (!unresponsive(s)) out = world_->jawState(index_);
  return s;
}

}  // namespace stentsew::sim
