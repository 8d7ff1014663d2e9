stentsew: demos/1
rate: 20  # Hz, camera frame rate
camera: camera/stereo.yaml
T_m_s0: {p: [0.021999999999999999, 0, 0.033000000000000002], q: [0, 0.70710678118654757, 0, 0.70710678118654746]}  # slot s0 in the mandrel frame
needle: {radius: 0.0040000000000000001, arc: 3.1415926535897931, wire_diameter: 0.00040000000000000002, grip_angle: 1.0471975511965976}
synthetic: true  # produced by the demonstration synthesiser, not recorded
generator: stentsew synth-demos --trials 5 --seed 1 --design designs/A.yaml --slot 0
