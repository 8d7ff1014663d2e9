#pragma once
// Files of the simulated cell: the noise model (`stentsew: sim-noise/1`) and injected
// faults (`stentsew: sim-faults/1`).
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
#include "sim/sim_world.hpp"

namespace stentsew::sim {

SimNoise readSimNoise(const std::string& path);
SimNoise parseSimNoise(const std::string& yaml_text, const std::string& file = "<string>");

// share/sim/noise.yaml next to the default cell file (cell::defaultCellPath()).
std::string defaultSimNoisePath();

// Faults injected into the simulated cell (SimFaults, sim_world.hpp), for testing how a run
// copes with them. Every window is [from, until) in s on the simulation clock (the cell
// clock: `stentsew run` prints it as `t = ...`; every run, a resumed one too, starts the
// simulated cell afresh at t = 0), 0 <= from < until; arms are A, B, C, needle drivers A, B;
// forces in N in the force-sensing frame f.
//
//   stentsew: sim-faults/1
//   arm_unresponsive: {B: [12.0, 14.5]}       # calls block for driver_timeout, then Timeout
//   arm_refuse_commands: {C: 3}               # the next 3 commands are refused
//   needle_driver_unresponsive: {A: [20, 21]}
//   force_unresponsive: [30, 31]              # the force sensor gives no reading
//   force_spike: {window: [30.2, 30.4], force: [0, 0, 50]}   # added to the readings
//   camera_dropout: [5.0, 7.5]                # frames exposed in it never arrive
//   occlusions:                               # markers hidden in the images
//     - {markers: [0, 1, 2], window: [4, 10]}
//
// Every key is optional (a missing one injects nothing); force_spike's force defaults to
// SimFaults' (0, 0, 50) N. Unknown keys, wrong types, an empty or reversed window, an
// unknown arm and negative counts or ids are InputErrors naming the file and the key path.
SimFaults readSimFaults(const std::string& path);
SimFaults parseSimFaults(const std::string& yaml_text, const std::string& file = "<string>");

}  // namespace stentsew::sim
