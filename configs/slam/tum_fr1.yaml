# RGB-D tracking and mapping on TUM freiburg1 (Kinect v1, 640x480, 30 Hz):
#   inspectmap track --dataset rgbd_dataset_freiburg1_xyz --config configs/slam/tum_fr1.yaml --out RUN
# Every key is optional (the defaults are in lib/slam/slam_options.h (depth, dense: lib/rgbd/rgbd_options.h); a run writes all
# of them, effective, to RUN/config.yaml). The camera comes from the data set
# (configs/tum/fr1.yaml, chosen by the folder name).
dataset:
  tum_preset: fr1
slam:
  orb:
    num_features: 1000      # ORB-SLAM's TUM setting
    num_levels: 8
    scale_factor: 1.2
    initial_fast_threshold: 20
    min_fast_threshold: 7
  depth:
    min_depth_m: 0.2
    max_depth_m: 6.0
    max_point_depth_m: 4.0  # ORB-SLAM: 40 x baseline(0.08 m) = 3.2 m "close" depth
    sigma_inv_depth: 0.025  # ORB-SLAM's virtual baseline: 1 px / bf (40 px m)
    compensate_time_offset: false  # fr1's depth 13..15 ms ahead: no consistent gain on the suite
  tracking:
    min_inliers: 30
    local_keyframes: 12
  keyframes:
    min_tracked_ratio: 0.75
    max_frames: 30          # at least one keyframe per second at 30 Hz
  mapping:
    local_ba: true
    ba_keyframes: 10
  dense:                    # point-to-plane depth alignment to the reference keyframe
    enabled: false          # off: it lost on every replay of real TUM motion (docs/rgbd.md)
    sample_step_px: 8       # 80 x 60 samples of the frame's depth
    sigma_coeff: 0.0015     # Kinect v1: sigma_z = 0.0015 z^2 + 0.001 m
    weight: 5
    max_distance_m: 0.02
