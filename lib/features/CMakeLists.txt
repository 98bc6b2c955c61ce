# Feature front-end: homogenised ORB, FAST grid + KLT tracking, line segments (LSD, LBD,
# matching, tracking), uniformity, matching and mismatch rejection, rectified stereo
# matching, the Oxford benchmark (docs/features.md).
inspectmap_module(features
  SOURCES orb_extractor.cc uniformity.cc matching.cc oxford_bench.cc fast_grid.cc
          point_tracker.cc line_detector.cc line_matching.cc gms.cc feature_report.cc
          two_view_init.cc
          stereo_matching.cc
  PUBLIC_DEPS inspectmap::io opencv_core
  PRIVATE_DEPS opencv_features2d opencv_imgproc opencv_video opencv_calib3d
               opencv_line_descriptor opencv_flann opencv_imgcodecs
               nlohmann_json::nlohmann_json)
