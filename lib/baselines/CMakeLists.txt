# Peer baselines run on the same data as inspectmap's own systems: OpenCV contrib's
# RGB-D odometry, and wheel dead reckoning (docs/baselines.md).
inspectmap_module(baselines
  SOURCES opencv_rgbd_odometry.cc wheel_odometry.cc
  PUBLIC_DEPS inspectmap::io
  PRIVATE_DEPS inspectmap::eval inspectmap::inertial fmt::fmt opencv_core opencv_imgproc opencv_calib3d opencv_rgbd
               nlohmann_json::nlohmann_json)
