stentsew: camera/1
# Stereo camera calibration (left camera = camera frame c). 640 x 480 at 20 fps, as the
# paper's vision module. Intrinsics in pixels, distortion (k1, k2, p1, p2, k3) unitless.
width: 640
height: 480
rate: 20.0                 # frames per second
left:
  K: [[1000.0, 0.0, 319.5], [0.0, 1000.0, 239.5], [0.0, 0.0, 1.0]]
  distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
right:
  K: [[1000.0, 0.0, 319.5], [0.0, 1000.0, 239.5], [0.0, 0.0, 1.0]]
  distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
T_left_right: {p: [0.06, 0.0, 0.0], q: [1.0, 0.0, 0.0, 0.0]}   # 60 mm baseline
