inspectmap_module(io
  SOURCES trajectory.cc
  PUBLIC_DEPS inspectmap::sensors
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgcodecs)
