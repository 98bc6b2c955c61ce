# TUM RGB-D freiburg2 (Kinect), from https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats
cameras:
  - name: rgb
    model: radtan
    width: 640   # [px]
    height: 480  # [px]
    intrinsics: [520.9, 521.0, 325.1, 249.7]  # fx fy cx cy [px]
    distortion: [0.2312, -0.7849, -0.0033, -0.0001, 0.9172]  # k1 k2 p1 p2 k3
    rate_hz: 30
depth:
  depth_factor: 5000  # raw 16-bit units per metre
  max_depth_m: 10
