# Feature front-end: homogenised ORB, uniformity, matching and mismatch rejection,
# the Oxford benchmark (docs/features.md).
inspectmap_module(features
  SOURCES orb_extractor.cc uniformity.cc matching.cc oxford_bench.cc
  PUBLIC_DEPS inspectmap::io opencv_core
  PRIVATE_DEPS opencv_features2d opencv_imgproc opencv_video opencv_calib3d)
