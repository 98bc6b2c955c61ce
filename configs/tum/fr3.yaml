# TUM RGB-D freiburg3 (Asus Xtion): images are already undistorted (pinhole).
cameras:
  - name: rgb
    model: pinhole
    width: 640   # [px]
    height: 480  # [px]
    intrinsics: [535.4, 539.2, 320.1, 247.6]  # fx fy cx cy [px]
    rate_hz: 30
depth:
  depth_factor: 5000  # raw 16-bit units per metre
  max_depth_m: 10
