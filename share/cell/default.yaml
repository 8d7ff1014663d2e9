stentsew: cell/1
# The default cell: the simulated (and, with real drivers, the physical) layout of
# Huang et al.'s stent-graft sewing cell. Units: metres, radians, seconds, newtons.
# Poses are {p: [x, y, z] m, q: [w, x, y, z] unit quaternion}; T_a_b is the pose of b in a.
# World frame w: on the table top at the centre of the cell, z up. Robot C stands at +x
# and reaches towards the centre; the sewing arms A and B stand at -y and +y.
# Paths are relative to this file.

drivers: sim                           # the driver set `run` uses: sim = the built-in simulated cell

arms:
  A:                                   # sewing arm with needle driver A
    urdf: ../robots/iiwa7.urdf         # KUKA LBR iiwa 7 R800, kinematics and limits
    limits: ../robots/iiwa7.limits.yaml  # acceleration (rad/s^2) and jerk (rad/s^3) limits
    base_link: iiwa_link_0
    tip_link: iiwa_link_ee             # the media-flange face
    T_w_base: {p: [0.0, -0.75, 0.0], q: [0.7071067811865476, 0, 0, 0.7071067811865476]}  # facing +y, 0.75 m out: with the jaws horizontal at the sewing pose, a closer base folds joint 4 past its limit
    q_home: [0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]   # rad, a safe posture clear of the mandrel
  B:                                   # sewing arm with needle driver B
    urdf: ../robots/iiwa7.urdf
    limits: ../robots/iiwa7.limits.yaml
    base_link: iiwa_link_0
    tip_link: iiwa_link_ee
    T_w_base: {p: [0.0, 0.75, 0.0], q: [0.7071067811865476, 0, 0, -0.7071067811865476]}  # facing -y
    q_home: [0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]
  C:                                   # holds the mandrel on the force sensor and adaptor
    urdf: ../robots/iiwa14.urdf        # KUKA LBR iiwa 14 R820
    limits: ../robots/iiwa14.limits.yaml
    base_link: iiwa_link_0
    tip_link: iiwa_link_ee
    T_w_base: {p: [0.82, 0.0, 0.0], q: [0.0, 0.0, 0.0, 1.0]}   # yawed 180 deg: facing -x
    q_home: [0.0, 0.5, 0.0, -1.2, 0.0, -0.6, 0.0]

# Where slots are presented: when slot s_i is delivered, its frame coincides with T_w_sew
# (slot normal up towards the camera, long axis along -x). Demonstrations were recorded
# on slot s0 at this pose. 0.25 m above the table, between the sewing arms.
sewing_pose:
  T_w_sew: {p: [0.0, 0.0, 0.28], q: [0.0, 0.0, 0.0, 1.0]}

camera:                                 # stereo camera above the workspace, looking down
  T_w_c: {p: [0.04, 0.0, 0.73], q: [0.0, 0.7071067811865476, 0.7071067811865476, 0.0]}   # 0.45 m above the sewing pose, optical z down (-z_w), image x along +y_w (A left, B right), image y along +x_w (C below)
  calibration: camera/stereo.yaml       # intrinsics, distortion, baseline (stentsew: camera/1)

mandrel_adaptor:                        # octagonal prism between force sensor and mandrel
  faces: 8
  across_flats: 0.060                   # m, distance between opposite faces
  length: 0.040                         # m, along the flange axis
  T_ee_adaptor: {p: [0.0, 0.0, 0.045], q: [1.0, 0.0, 0.0, 0.0]}  # adaptor centre on C's flange
  markers:                              # one ArUco marker per face, face i at angle i*45 deg
    dictionary: DICT_4X4_50
    ids: [0, 1, 2, 3, 4, 5, 6, 7]
    size: 0.020                         # m, black border edge length
  # The mandrel frame m (the CAD file's frame: axis +z, its end face at z = 0) on C's
  # flange: coaxial with the flange, its end 0.065 m out (force sensor + adaptor).
  T_ee_m: {p: [0.0, 0.0, 0.065], q: [1.0, 0.0, 0.0, 0.0]}

force_sensor:                           # between C's flange and the adaptor
  model: OptoForce OMD-20-FE-200N
  range: 200.0                          # N, rated force along z
  T_ee_f: {p: [0.0, 0.0, 0.0125], q: [1.0, 0.0, 0.0, 0.0]}   # sensing frame on the flange
  tension_threshold: 2.0                # N, thread pull stops above this

needle_drivers:                         # motorised needle drivers on A's and B's flanges
  A:
    # jaw frame d (lib/vision/needle_model.hpp: x along the jaws = the flange's z)
    T_ee_d: {p: [0.0, 0.0, 0.16], q: [0.7071067811865476, 0.0, -0.7071067811865476, 0.0]}
    max_opening: 0.004                  # m, jaw opening
    adaptor:                            # pentagonal prism with a marker per face
      faces: 5
      across_flats: 0.036
      length: 0.030
      T_ee_adaptor: {p: [0.0, 0.0, 0.06], q: [1.0, 0.0, 0.0, 0.0]}
      markers: {dictionary: DICT_4X4_50, ids: [10, 11, 12, 13, 14], size: 0.020}
  B:
    T_ee_d: {p: [0.0, 0.0, 0.16], q: [0.7071067811865476, 0.0, -0.7071067811865476, 0.0]}
    max_opening: 0.004
    adaptor:
      faces: 5
      across_flats: 0.036
      length: 0.030
      T_ee_adaptor: {p: [0.0, 0.0, 0.06], q: [1.0, 0.0, 0.0, 0.0]}
      markers: {dictionary: DICT_4X4_50, ids: [20, 21, 22, 23, 24], size: 0.020}
