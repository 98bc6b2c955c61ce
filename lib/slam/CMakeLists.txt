# The keyframe SLAM core (issues 6 and 14): one ORB keyframe tracker, local mapper and
# local BA for depth-image (RGB-D), stereo and monocular cameras; the run over a data set.
inspectmap_module(slam
  SOURCES slam_options.cc working_map.cc observation.cc epipolar_grid.cc keyframe_tracker.cc local_ba.cc loop_closure.cc
          slam_run.cc saved_run_wheels.cc
  PUBLIC_DEPS inspectmap::rgbd inspectmap::features inspectmap::map inspectmap::io inspectmap::optim opencv_core
              Ceres::ceres
  PRIVATE_DEPS inspectmap::sensors opencv_calib3d opencv_imgproc fmt::fmt
               nlohmann_json::nlohmann_json)
target_compile_definitions(inspectmap_slam PRIVATE INSPECTMAP_VERSION="${PROJECT_VERSION}"
                           INSPECTMAP_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
