stentsew: sim-noise/1
# The simulated cell's noise model (lib/sim/sim_noise.hpp documents every entry).
# Defaults from the hardware of Huang et al. (Sections III-IV). Units: m, rad, s, N,
# grey levels, px. Select another file with `stentsew run --noise FILE`; a missing key
# keeps the default below.

registration:          # hand-eye registration error of every arm's base, per run and arm
  position: 0.002      # m, exact magnitude, random direction
  rotation: 0.0174533  # rad (1 deg), exact magnitude, random axis

arm:                   # KUKA LBR iiwa
  repeatability: 0.0001   # m, RMS flange position deviation unseen by the encoders
  correlation_time: 0.5   # s of motion over which that deviation changes

camera:                # 640 x 480 stereo at 20 fps (rate from the cell file)
  latency: 0.05        # s, one frame
  frame_drop_rate: 0.0 # fraction of frames that never arrive
  image_noise_sigma: 2.0  # grey levels, additive Gaussian
  blur_sigma: 0.7      # px, Gaussian

needle_slip:           # at each capture of the needle by a driver (uniform in +-)
  translation: 0.001   # m along the jaws
  rotation: 0.0872665  # rad (5 deg) about each axis of the jaw frame
  realised: free       # the needle moves by it once the new jaws alone hold it (not the
                       # other driver, not the fabric); capture: at the capture itself

fabric:
  slack: 0.0003        # m, standard deviation of the stitch size (Dacron over the slot)

thread:
  entanglement_rate: 0.03   # per stitch (the paper's 4 of 124)

force_sensor:          # OptoForce OMD-20-FE-200N, tared
  force_sigma: 0.02    # N per axis
  torque_sigma: 0.0005 # N m per axis
