# The depth-image source of the keyframe SLAM core: depth options and the dense depth
# alignment (issue 6). The tracker itself is lib/slam.
inspectmap_module(rgbd
  SOURCES rgbd_options.cc dense_depth.cc
  PUBLIC_DEPS inspectmap::sensors inspectmap::geometry inspectmap::util opencv_core
  PRIVATE_DEPS opencv_imgproc)
