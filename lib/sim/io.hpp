#pragma once
// Files of the simulated cell: the noise model (`stentsew: sim-noise/1`).
//
//   stentsew: sim-noise/1
//   registration: {position: 0.002, rotation: 0.0174533}     # m, rad (exact magnitudes)
//   arm: {repeatability: 0.0001, correlation_time: 0.5}       # m RMS, s
//   camera: {latency: 0.05, frame_drop_rate: 0, image_noise_sigma: 2.0, blur_sigma: 0.7}
//   needle_slip: {translation: 0.001, rotation: 0.0872665}    # m, rad (uniform, +-)
//   fabric: {slack: 0.0003}                                    # m, stitch-size std. dev.
//   thread: {entanglement_rate: 0.03}
//   force_sensor: {force_sigma: 0.02, torque_sigma: 0.0005}   # N, N m
//
// Every section and key is optional (a missing one keeps SimNoise's default, the paper's
// hardware); unknown keys, wrong types and values out of range are InputErrors naming the
// file and the key path.
#include <string>

#include "sim/sim_noise.hpp"

namespace stentsew::sim {

SimNoise readSimNoise(const std::string& path);
SimNoise parseSimNoise(const std::string& yaml_text, const std::string& file = "<string>");

// share/sim/noise.yaml next to the default cell file (cell::defaultCellPath()).
std::string defaultSimNoisePath();

}  // namespace stentsew::sim
