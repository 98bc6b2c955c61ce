# Example inspectmap sensor rig (format: lib/sensors/calibration.h, ReadRigYaml).
# Every section is optional; unknown keys are errors. Units: pixels, metres,
# seconds, radians. Poses are body_from_<sensor> (p_body = T * p_sensor).
cameras:
  - name: cam0                      # EuRoC MAV cam0
    model: radtan                   # pinhole | radtan | equidistant
    width: 752                      # [px]
    height: 480                     # [px]
    intrinsics: [458.654, 457.296, 367.215, 248.375]  # fx fy cx cy [px]
    distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]  # k1 k2 p1 p2 [k3]
    # 4x4 row-major homogeneous matrix ...
    body_from_camera: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
                       0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
                       -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
                       0.0, 0.0, 0.0, 1.0]
    rate_hz: 20                     # [Hz]
  - name: fisheye                   # a Kannala-Brandt camera
    model: equidistant
    width: 512
    height: 512
    intrinsics: [190.978, 190.973, 254.932, 256.897]
    distortion: [0.0034823894, 0.000715034, -0.0020532361, 0.000202935]  # k1 k2 k3 k4
    # ... or a unit quaternion (w, x, y, z) and a translation [m].
    body_from_camera: {quaternion_wxyz: [1, 0, 0, 0], translation: [0.1, 0, 0]}
    rate_hz: 20
imu:
  name: imu0
  gyro_noise_density: 1.6968e-04    # [rad/s/sqrt(Hz)]
  gyro_random_walk: 1.9393e-05      # [rad/s^2/sqrt(Hz)]
  accel_noise_density: 2.0e-3       # [m/s^2/sqrt(Hz)]
  accel_random_walk: 3.0e-3         # [m/s^3/sqrt(Hz)]
  body_from_imu: {quaternion_wxyz: [1, 0, 0, 0], translation: [0, 0, 0]}
  rate_hz: 200                      # [Hz]
wheel:
  radius_left_m: 0.1                # [m]
  radius_right_m: 0.1               # [m]
  baseline_m: 0.5                   # wheel separation [m]
  ticks_per_revolution: 0           # 0 = input is wheel angular speed [rad/s]
  speed_noise_density: 0.01         # [m/s/sqrt(Hz)]
  body_from_wheel: {quaternion_wxyz: [1, 0, 0, 0], translation: [0, 0, -0.2]}
  rate_hz: 100                      # [Hz]
depth:
  depth_factor: 5000                # raw depth units per metre
  max_depth_m: 10                   # [m]
