# rectification.h exposes cv::Mat, hence opencv_core is public.
inspectmap_module(sensors
  SOURCES camera.cc calibration.cc rectification.cc
  PUBLIC_DEPS inspectmap::geometry opencv_core
  PRIVATE_DEPS yaml-cpp opencv_imgproc opencv_calib3d)
