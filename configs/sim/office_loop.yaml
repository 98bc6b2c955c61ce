# A ground robot driving the office floor's loop once and a little more (the start seen
# again: a loop to close): 17 m east along the south corridor, north through the open
# office, 17 m west along the north corridor (8 m of it texture-poor), south along the
# west corridor, then 5 m east again; 90 deg turns in place. Camera + depth, IMU,
# wheels with calibration errors and slips (the corridor robot's sensors).
#   inspectmap simulate --scenario configs/sim/office_loop.yaml --out run
world: worlds/office_loop.yaml
format: inspection
seed: 1
trajectory:
  profile: ground_robot
  start: [-8.5, -5.5, 0.3, 0]    # x y z [m] yaw [deg]
  drive: [0, 0, 2,  0.5, 0, 34,  0, 45, 2,  0.5, 0, 22,  0, 45, 2,  0.5, 0, 34,  0, 45, 2,  0.5, 0, 22,  0, 45, 2,  0.5, 0, 10,  0, 0, 2]  # v w_deg_s s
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
