# The corridor robot with a badly calibrated odometry: the true wheel radii are 3 % larger
# (left) and 2 % smaller (right) than the nominal 0.1 m written to wheel0/sensor.yaml, the
# true baseline 3 % wider, and a wheel slips three times a minute. Drives 20 m at
# 0.5 m/s, turns in place, drives back, turns again (92 s, 1380 frames; ends where it
# started, facing the way it started). Dead reckoning of these wheels turns ~6 deg per
# metre of travel; the visual-wheel system must calibrate them online (docs/wvslam.md).
#   inspectmap simulate --scenario configs/sim/corridor_robot_calib3.yaml --out run
world: worlds/corridor.yaml
format: inspection
seed: 3
trajectory:
  profile: ground_robot
  start: [0, 0, 0.3, 0]          # x y z [m] yaw [deg]
  drive: [0, 0, 2,  0.5, 0, 40,  0, 45, 4,  0.5, 0, 40,  0, 45, 4,  0, 0, 2]  # v w_deg_s s
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [400, 400, 319.5, 239.5]
  rate_hz: 15
  stereo: false
  mount_xyz: [0.25, 0, 0.6]      # camera 0.9 m above the floor
depth:
  enabled: true
  max_depth_m: 8
wheel:
  enabled: true
  rate_hz: 100
  radius_m: 0.1
  baseline_m: 0.5
  radius_error_left: 0.03
  radius_error_right: -0.02
  baseline_error: 0.03
  slip_rate_per_min: 3
