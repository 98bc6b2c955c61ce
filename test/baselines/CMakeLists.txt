# tests of lib/baselines: the OpenCV RGB-D odometry peer on the real TUM slices and on a
# simulated office_desk run; `inspectmap baseline` end to end.
inspectmap_test(baselines opencv_rgbd_odometry SOURCES opencv_rgbd_odometry_test.cc
                DEPS inspectmap::baselines inspectmap::eval inspectmap::sim opencv_core opencv_imgcodecs)
target_compile_definitions(test_baselines_opencv_rgbd_odometry PRIVATE
    INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
inspectmap_test(baselines baseline_cli SOURCES baseline_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_baselines_baseline_cli PRIVATE
    INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>" INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
target_include_directories(test_baselines_baseline_cli PRIVATE ${PROJECT_SOURCE_DIR}/test/tools)
add_dependencies(test_baselines_baseline_cli inspectmap)
