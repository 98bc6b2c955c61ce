# The sliding-window visual-inertial odometry (issue 15): options, in-motion
# initialisation (SfM + visual-inertial alignment), the window with marginalisation,
# and the run over a data set.
inspectmap_module(estimator
  SOURCES vio_options.cc vio_init.cc sliding_window.cc vio_consistency.cc vio_run.cc
  PUBLIC_DEPS inspectmap::frontend inspectmap::inertial inspectmap::optim inspectmap::map
              inspectmap::io opencv_core
  PRIVATE_DEPS inspectmap::geometry opencv_calib3d fmt::fmt nlohmann_json::nlohmann_json Ceres::ceres)
target_compile_definitions(inspectmap_estimator PRIVATE INSPECTMAP_VERSION="${PROJECT_VERSION}")
