# Monocular keyframe SLAM on EuRoC MAV (cam0 only, 752x480 radtan, tracked on the
# distorted image with the camera model). Evaluate with --align sim3.
track:
  system: mono
slam:
  orb:
    num_features: 1000
  tracking:
    last_frame_radius_px: 15
  keyframes:
    min_tracked_ratio: 0.9
