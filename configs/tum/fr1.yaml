# TUM RGB-D freiburg1 (Kinect), from https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats
# The depth images of the TUM sequences are already registered to the RGB camera.
cameras:
  - name: rgb
    model: radtan
    width: 640   # [px]
    height: 480  # [px]
    intrinsics: [517.3, 516.5, 318.6, 255.3]  # fx fy cx cy [px]
    distortion: [0.2624, -0.9531, -0.0054, 0.0026, 1.1633]  # k1 k2 p1 p2 k3
    rate_hz: 30
depth:
  depth_factor: 5000  # raw 16-bit units per metre
  max_depth_m: 10
