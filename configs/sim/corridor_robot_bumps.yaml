# The corridor robot over a bumpy floor: seven thresholds / cable ramps across the
# corridor every 2.5 m (0.6 m wide, 15 mm high: up to 5.8 deg of pitch while the robot
# rolls over one), plus one oblique 20 mm ramp (pitch and roll together). Otherwise the
# calibration run's drive (20 m at 0.5 m/s, a turn in place, back, a turn; 92 s, 1380
# frames) with the main corridor run's wheel errors (+0.4 % / -0.3 % radius, +2 %
# baseline, a slip a minute). The wheels read the distance along the floor's surface,
# the body's height and tilt leave the floor plane: the visual-wheel system's planar
# priors are tested against a floor that is not flat (docs/wvslam.md).
#   inspectmap simulate --scenario configs/sim/corridor_robot_bumps.yaml --out run
world: worlds/corridor.yaml
format: inspection
seed: 5
trajectory:
  profile: ground_robot
  start: [0, 0, 0.3, 0]          # x y z [m] yaw [deg]
  drive: [0, 0, 2,  0.5, 0, 40,  0, 45, 4,  0.5, 0, 40,  0, 45, 4,  0, 0, 2]  # v w_deg_s s
  # x y [m] direction [deg] width [m] height [m] per bump
  bumps: [2.5, 0, 0, 0.6, 0.015,   5, 0, 0, 0.6, 0.015,   7.5, 0, 0, 0.6, 0.015,
          10, 0, 0, 0.6, 0.015,   12.5, 0, 0, 0.6, 0.015,   15, 0, 0, 0.6, 0.015,
          17.5, 0, 0, 0.6, 0.015,   8.75, 0, 35, 0.8, 0.02]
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
  radius_error_left: 0.004
  radius_error_right: -0.003
  baseline_error: 0.02
  slip_rate_per_min: 1
