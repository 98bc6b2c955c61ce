# EuRoC MH_04_difficult replayed for the VIO (issue 15): the first 58 s of the real motion
# (ground truth, spline-fitted) in the simulated machine hall; camera and IMU as in V1_01_easy.yaml.
# 58 s, not 60: the first 60 s span 19.44 m in x, too long to keep 0.3 m from both walls of
# the 20 m hall; the first 58 s fit with [-6.3, -2.1, 1.3] (check_replay_clearance.py).
# The real-IMU variant is MH_04_difficult_real_imu.yaml.
world: ../worlds/machine_hall.yaml
format: euroc
seed: 1
duration_s: 58
trajectory:
  profile: replay
  replay_file: ../../../../shared/data/euroc/groundtruth/MH_04_difficult.txt
  replay_start_s: 0
  replay_offset: [-6.3, -2.1, 1.3]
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
