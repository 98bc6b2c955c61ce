# A later inspection of the corridor (configs/sim/corridor_robot.yaml made the map): the
# robot starts 4 m further in and 0.35 m to the left, drives 30 m at 0.6 m/s, turns and
# comes back, under a dimmer light with a stronger exposure swing. Same world frame as
# the mapping run (pipelines/relocalise.yaml, docs/localise.md).
world: worlds/corridor.yaml
format: inspection
seed: 2
trajectory:
  profile: ground_robot
  start: [4, 0.35, 0.3, 0]       # x y z [m] yaw [deg]
  drive: [0, 0, 2,  0.6, 0, 50,  0, 45, 4,  0.6, 0, 30,  0, 0, 2]  # v w_deg_s s
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [400, 400, 319.5, 239.5]
  rate_hz: 15
  stereo: false
  mount_xyz: [0.25, 0, 0.6]
render:
  brightness: 0.85
  exposure_amplitude: 0.3
depth:
  enabled: true
  max_depth_m: 8
wheel:
  enabled: true
  rate_hz: 100
  radius_m: 0.1
  baseline_m: 0.5
