inspectmap_module(sensors
  SOURCES sensors.cc
  PUBLIC_DEPS inspectmap::geometry
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgproc opencv_calib3d)
