#pragma once
// The simulated cell: its drivers (lib/cell's interfaces, for the executor) and its world
// (ground truth, for the report's scoring and tests only).
//
//   const cell::CellConfig cfg = cell::readCellConfig(cell::defaultCellPath());
//   const SimNoise noise = readSimNoise(defaultSimNoisePath());
//   SimCell sim = makeSimCell(cfg, noise, design::designTruth(spec), seed);
//   exec(sim.drivers);                       // only the interfaces
//   StitchScore s = sim.world->scoreAttempt(t0, t1);   // the report
//
// Drivers: arms A, B, C (SimArmDriver), needle drivers A, B (SimNeedleDriver), the force
// sensor (SimForceSensor), the clock (SimClock); the camera is null until the renderer's
// SimCamera is added.
#include <memory>

#include "cell/cell_config.hpp"
#include "cell/drivers.hpp"
#include "design/mandrel.hpp"
#include "sim/sim_noise.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

struct SimCell {
  cell::Drivers drivers;
  std::shared_ptr<SimWorld> world;
};

SimCell makeSimCell(const cell::CellConfig& cell, const SimNoise& noise,
                    const design::DesignTruth& truth, unsigned seed,
                    const SimOptions& options = {});

}  // namespace stentsew::sim
