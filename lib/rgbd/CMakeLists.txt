# RGB-D tracking and mapping (issue 6): tracker, local BA, the run over a data set.
inspectmap_module(rgbd
  SOURCES rgbd_options.cc rgbd_map.cc rgbd_tracker.cc local_ba.cc dense_depth.cc rgbd_run.cc
  PUBLIC_DEPS inspectmap::features inspectmap::map inspectmap::io opencv_core
  PRIVATE_DEPS inspectmap::optim opencv_calib3d opencv_imgproc Ceres::ceres fmt::fmt
               nlohmann_json::nlohmann_json)
target_compile_definitions(inspectmap_rgbd PRIVATE INSPECTMAP_VERSION="${PROJECT_VERSION}"
                           INSPECTMAP_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
