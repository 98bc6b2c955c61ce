# scripts/rgbd_suite.sh: TUM fr2_desk (first 25 s) replayed in the office; see ../tum_replay_office.yaml.
# A REAL hand-held TUM RGB-D camera motion (its motion-capture ground truth, smoothing-
# spline fitted) replayed in the office (worlds/office_desk.yaml, a 4 x 4 x 2.8 m room),
# with what makes real fr1 data hard: motion blur over a 20 ms exposure, auto-exposure
# swings, Kinect-like depth noise and holes, and a depth camera that captures 15 ms
# before the colour one (fr1's depth stamps lead its colour stamps by 10-20 ms). The
# ground truth is the colour camera's optical frame, so body = camera. Default: the
# first 25 s of fr1/desk, centred in the room; scripts/rgbd_suite.sh replays these motions
# with the files in tum_replay/ (one per motion).
#   inspectmap simulate --scenario configs/sim/tum_replay_office.yaml --out run
world: ../worlds/office_desk.yaml
format: tum
seed: 1
duration_s: 25
trajectory:
  profile: replay
  replay_file: ../../../../shared/data/tum/groundtruth/rgbd_dataset_freiburg2_desk.txt
  replay_start_s: 0
  replay_offset: [-1.15, 2.26, 0]   # the window's centre to the room's (x, y)
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [517.3, 516.5, 318.6, 255.3]
  rate_hz: 30
  stereo: false
  body_from_camera: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]
  motion_blur_samples: 4
  exposure_time_s: 0.02
depth:
  enabled: true
  max_depth_m: 6
  time_offset_s: -0.015
imu:
  enabled: false
wheel:
  enabled: false
