# Peer baselines run on the same data as inspectmap's own systems: OpenCV contrib's
# RGB-D odometry (docs/baselines.md).
inspectmap_module(baselines
  SOURCES opencv_rgbd_odometry.cc
  PUBLIC_DEPS inspectmap::io
  PRIVATE_DEPS inspectmap::eval opencv_core opencv_imgproc opencv_calib3d opencv_rgbd
               nlohmann_json::nlohmann_json)
