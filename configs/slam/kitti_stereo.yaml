# Stereo keyframe SLAM on KITTI odometry (image_0 + image_1, rectified as given,
# baseline 0.54 m from calib.txt P0/P1). One preset for sequences 00-12 (the camera
# comes from calib.txt; see kitti_mono.yaml).
#   inspectmap track --dataset KITTI_SEQ --config configs/slam/kitti_stereo.yaml --out RUN
track:
  system: stereo
slam:
  orb:
    num_features: 2000
  stereo:
    close_depth_baselines: 35   # ORB-SLAM's KITTI ThDepth
  mapping:
    triangulate: true
    fuse: true
