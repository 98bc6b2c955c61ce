# Stereo keyframe SLAM on EuRoC MAV (cam0 + cam1, 752x480 radtan at 20 Hz, rectified
# with the data set's sensor.yaml by sensors/rectification.h; baseline 0.11 m).
#   inspectmap track --dataset MH_01_easy --config configs/slam/euroc_stereo.yaml --out RUN
#   inspectmap eval --ref MH_01_easy/mav0/state_groundtruth_estimate0/data.csv --est RUN/trajectory.txt --align se3
# Every key is optional: the defaults are DefaultSlamOptions(stereo) (lib/slam/slam_options.h).
track:
  system: stereo
slam:
  orb:
    num_features: 1200      # ORB-SLAM's EuRoC stereo setting
  stereo:
    close_depth_baselines: 35  # ORB-SLAM's EuRoC ThDepth
    max_gap_s: 0.003
  mapping:
    triangulate: true
    fuse: true
