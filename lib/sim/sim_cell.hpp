#pragma once
// The simulated cell: its drivers (lib/cell's interfaces, for the executor) and its world
// (ground truth, for the report's scoring and tests only).
//
//   const cell::CellConfig cfg = cell::readCellConfig(cell::defaultCellPath());
//   const SimNoise noise = readSimNoise(defaultSimNoisePath());
//   SimCell sim = makeSimCell(cfg, noise, design::designTruth(spec), seed, {},
//                            vision::readStereoCalibration(cfg.camera.calibration));
//   exec(sim.drivers);                       // only the interfaces
//   StitchScore s = sim.world->scoreAttempt(t0, t1);   // the report
//
// Drivers: arms A, B, C (SimArmDriver), needle drivers A, B (SimNeedleDriver), the force
// sensor (SimForceSensor), the clock (SimClock), the stereo camera (SimCamera).
#include <memory>
#include <optional>

#include "cell/cell_config.hpp"
#include "cell/drivers.hpp"
#include "design/mandrel.hpp"
#include "sim/sim_camera.hpp"
#include "sim/sim_noise.hpp"
#include "sim/sim_world.hpp"

namespace stentsew::sim {

struct SimCell {
  cell::Drivers drivers;
  std::shared_ptr<SimWorld> world;
};

// `camera`: the stereo calibration the simulated camera renders with (e.g.
// vision::readStereoCalibration(cell.camera.calibration)); without one drivers.camera is
// null (a cell without vision, for tests of the rest).
SimCell makeSimCell(const cell::CellConfig& cell, const SimNoise& noise,
                    const design::DesignTruth& truth, unsigned seed,
                    const SimOptions& options = {},
                    const std::optional<vision::StereoCamera>& camera = std::nullopt,
                    const SimCameraOptions& camera_options = {});

}  // namespace stentsew::sim
