# TUM fr2/pioneer_360 replayed by a ground robot in the hall: the real Pioneer's forward
# speed and yaw rate (from the Kinect's ground truth: its optical axis is the heading)
# driven through a differential drive, with a camera + depth, an IMU and wheels with
# calibration errors and slips (the corridor robot's sensors). The ground truth is of
# the body (the robot base), exact.
#   inspectmap simulate --scenario configs/sim/hall_pioneer_360.yaml --out run
world: worlds/hall.yaml
format: inspection
seed: 1
trajectory:
  profile: ground_replay
  replay_file: ../../../shared/data/tum/groundtruth/rgbd_dataset_freiburg2_pioneer_360.txt
  replay_forward_axis: z
  replay_knot_s: 0.1
  replay_smoothing: 0.01
  start: [0, 0, 0.3, 0]          # z: the body's height [m]
  drive_knot_s: 0.1
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [400, 400, 319.5, 239.5]
  rate_hz: 15
  stereo: false
  mount_xyz: [0.1, 0, 0.6]       # camera 0.9 m above the floor
depth:
  enabled: true
  max_depth_m: 8
wheel:
  enabled: true
  rate_hz: 100
  radius_m: 0.1
  baseline_m: 0.5
