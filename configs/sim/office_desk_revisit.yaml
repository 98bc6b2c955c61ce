# A later visit of the office desk (configs/sim/office_desk_handheld.yaml made the map):
# another hand-held path over the same desk (different waypoints, order and wobble), a
# darker image with a stronger auto-exposure swing, and two objects moved on the desk
# (the mug and the box: a world edit). The ground truth is in the same world frame as
# the mapping run's, so localisation in the map is evaluated in one frame
# (pipelines/relocalise.yaml, docs/localise.md).
world: worlds/office_desk.yaml
format: tum
seed: 2
world_moves: [20, -0.15, -0.10, 0,     # the mug (cylinder), 18 cm towards the keyboard
              22, 0, -0.35, 0]         # the box, 35 cm towards the front edge
trajectory:
  profile: handheld
  speed_m_s: 0.3
  wobble_deg: 12
  wobble_dt_s: 0.3
  waypoints: [0.8, -0.5, 1.5, 120,   0.2, -0.8, 1.35, 95,   -0.5, -0.6, 1.5, 70,
              -0.9, -0.2, 1.45, 45,  -0.4, -0.5, 1.4, 80,    0.5, -0.45, 1.5, 110]
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [517.3, 516.5, 318.6, 255.3]
  rate_hz: 30
  stereo: false
  mount_xyz: [0, 0, 0]
  mount_pitch_deg: 35
render:
  brightness: 0.8
  exposure_amplitude: 0.35
  exposure_period_s: 5
depth:
  enabled: true
  max_depth_m: 6
imu:
  enabled: false
