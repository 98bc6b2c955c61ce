# Ground robot inspecting the 60 m corridor: drives 50 m at 0.5 m/s, turns in place,
# drives back (a loop), turns again. Inspection-run layout: camera + depth + IMU +
# wheels + ground truth.  inspectmap simulate --scenario configs/sim/corridor_robot.yaml --out run
world: worlds/corridor.yaml
format: inspection
seed: 1
trajectory:
  profile: ground_robot
  start: [0, 0, 0.3, 0]          # x y z [m] yaw [deg]
  drive: [0, 0, 2,  0.5, 0, 100,  0, 45, 4,  0.5, 0, 100,  0, 45, 4,  0, 0, 2]  # v w_deg_s s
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
