# The VIO's visual front end (issue 15): gyro-predicted FAST + KLT tracks with RANSAC,
# observations in normalised coordinates for the sliding-window estimator.
inspectmap_module(frontend
  SOURCES feature_frontend.cc direct_alignment.cc semi_direct_tracker.cc stereo_matcher.cc
  PUBLIC_DEPS inspectmap::features inspectmap::sensors inspectmap::geometry opencv_core
  PRIVATE_DEPS opencv_calib3d opencv_imgproc opencv_video)
