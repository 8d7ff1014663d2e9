#pragma once
// cell::Clock of the simulated cell: now() is the simulation time; sleepUntil(t) advances
// the simulation in its fixed steps until t, so the executor's control loop paces it.
#include <memory>

#include "cell/clock.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

class SimClock : public cell::Clock {
 public:
  explicit SimClock(std::shared_ptr<SimWorld> world) : world_(std::move(world)) {}
  double now() const override { return world_->time(); }
  void sleepUntil(double t) override { world_->advanceTo(t); }

 private:
  std::shared_ptr<SimWorld> world_;
};

}  // namespace stentsew::sim
