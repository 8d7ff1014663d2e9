#pragma once
// The simulated cell's noise model (`stentsew: sim-noise/1`, share/sim/noise.yaml, read
// by sim/io.hpp). Defaults are taken from the paper's hardware (Huang et al., Sections III
// and IV): KUKA LBR iiwa arms registered to the camera by hand-eye calibration, a 640 x 480
// stereo camera at 20 fps, surgical needle drivers gripping a 1/2-circle needle, Dacron
// fabric on a 3D-printed mandrel, an OptoForce OMD-20 sensor. Units: m, rad, s, N, grey
// levels (0-255), px. What each entry perturbs:
//  - registration_*: the true base of every arm differs from the cell file's T_w_base by
//    T_err = (rotation of exactly registration_rotation about a random axis, translation of
//    exactly registration_position in a random direction), T_w_base_true = T_w_base * T_err,
//    drawn per run (seed) and per arm.
//  - arm_repeatability: RMS of the flange's position deviation from the nominal forward
//    kinematics of the encoder angles (a Gauss-Markov process that evolves while the arm
//    moves, correlation over arm_correlation_time of motion); the encoders do not see it.
//  - camera_*: frames are exposed every 1/rate and arrive camera_latency later; a fraction
//    frame_drop_rate of them never arrives; images get Gaussian blur and noise.
//  - slip_*: at each capture of the needle by a driver its pose in the jaw frame d changes
//    by Trans(tx x_d) Rx(rx) Ry(ry) Rz(rz), tx uniform in +-slip_translation, each angle
//    uniform in +-slip_rotation (vision/needle_model.hpp's NeedleOffset form). The needle
//    settles into the jaws, moving by that slip, once they alone hold it (sim_world.hpp);
//    slip_at_capture: at the capture itself, even while the other driver clamps it and it
//    passes through the fabric (needle_slip.realised: capture; the default is free).
//  - fabric_slack: standard deviation of the stitch size about its geometric value.
//  - entanglement_rate: probability that the thread entangles in a stitch.
//  - force_sigma / torque_sigma: white noise on each axis of the force sensor.
#include <cmath>

namespace stentsew::sim {

struct SimNoise {
  double registration_position = 0.002;             // m
  double registration_rotation = 1.0 * M_PI / 180;  // rad
  double arm_repeatability = 0.0001;                // m, RMS
  double arm_correlation_time = 0.5;                // s of motion
  double camera_latency = 0.05;                     // s (one frame at 20 fps)
  double frame_drop_rate = 0.0;                     // fraction of frames
  double image_noise_sigma = 2.0;                   // grey levels
  double image_blur_sigma = 0.7;                    // px
  double slip_translation = 0.001;                  // m, along the jaws
  double slip_rotation = 5.0 * M_PI / 180;          // rad, about each axis of d
  bool slip_at_capture = false;
  double fabric_slack = 0.0003;                     // m, stitch-size standard deviation
  double entanglement_rate = 0.03;                  // per stitch
  double force_sigma = 0.02;                        // N per axis
  double torque_sigma = 0.0005;                     // N m per axis

  // No noise at all: for tests that check the physics alone.
  static SimNoise none() {
    SimNoise n;
    n.registration_position = n.registration_rotation = n.arm_repeatability = 0;
    n.camera_latency = n.frame_drop_rate = n.image_noise_sigma = n.image_blur_sigma = 0;
    n.slip_translation = n.slip_rotation = n.fabric_slack = n.entanglement_rate = 0;
    n.force_sigma = n.torque_sigma = 0;
    return n;
  }
};

}  // namespace stentsew::sim
