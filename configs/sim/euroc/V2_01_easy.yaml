# EuRoC V2_01_easy replayed for the VIO (issue 15): the first 60 s of the real motion
# (ground truth, spline-fitted) in the simulated vicon room of V1; camera and IMU as in V1_01_easy.yaml.
# Offset [0, 0, 0.3]: unshifted, the 19.8 s pass comes 0.04 m from the small box on the crate at
# (-3, 2.5, 1) (top z 1.2); raised 0.3 m: >= 0.33 m (scripts/check_replay_clearance.py --search).
# The real-IMU variant is V2_01_easy_real_imu.yaml.
world: ../worlds/vicon_room.yaml
format: euroc
seed: 1
duration_s: 60
trajectory:
  profile: replay
  replay_file: ../../../../shared/data/euroc/groundtruth/V2_01_easy.txt
  replay_start_s: 0
  replay_offset: [0, 0, 0.3]  # raised 0.3 m: 0.33 m above the box at (-3, 2.5, 1)
camera:
  model: radtan
  width: 752
  height: 480
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  rate_hz: 20
  stereo: false
  baseline_m: 0.11
  body_from_camera: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
                     0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
                     -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
                     0, 0, 0, 1]
imu:
  rate_hz: 200
  noise:
    gyro_noise_density: 1.6968e-04
    gyro_random_walk: 1.9393e-05
    accel_noise_density: 2.0e-3
    accel_random_walk: 3.0e-3
