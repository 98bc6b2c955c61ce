# Monocular keyframe SLAM on KITTI odometry (grey 1241x376 at 10 Hz, a car at up to
# 90 km/h). One preset for sequences 00-12: ORB-SLAM ships three KITTI files (00-02,
# 03, 04-12) only because they carry the camera; here the camera comes from each
# sequence's calib.txt (P0), so the tracker settings are the same for all of them.
#   inspectmap track --dataset KITTI_SEQ --config configs/slam/kitti_mono.yaml --out RUN
#   inspectmap eval --ref POSES.txt --ref-kitti-times KITTI_SEQ/times.txt --est RUN/trajectory.txt --align sim3
# Every key is optional: the defaults are DefaultSlamOptions(mono) (lib/slam/slam_options.h);
# a run writes all of them, effective, to RUN/config.yaml.
track:
  system: mono
slam:
  orb:
    num_features: 1000      # ORB-SLAM uses 2000; on the 07 slice 2000 gave 0.40 m ATE, 1000 0.36 m (docs/slam.md)
    scale_factor: 1.2
    num_levels: 8
    initial_fast_threshold: 20
    min_fast_threshold: 7
  tracking:
    last_frame_radius_px: 15   # ORB-SLAM's monocular motion-model window
  keyframes:
    min_tracked_ratio: 0.9     # ORB-SLAM's monocular ratio
    min_frames: 3              # offline there is no busy mapping thread to space keyframes
  mapping:
    triangulate: true
    fuse: true
    min_parallax_deg: 1.5
