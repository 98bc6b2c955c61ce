# tests of lib/slam: the RGB-D system on a simulated office-desk run and the real TUM
# fr1/xyz and fr1/desk slices, loss and recovery, and every bad input of issue 6.
inspectmap_test(slam rgbd SOURCES rgbd_test.cc
                DEPS inspectmap::slam inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_slam_rgbd PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(slam stereo SOURCES stereo_test.cc
                DEPS inspectmap::slam inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_slam_stereo PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(slam mono SOURCES mono_test.cc
                DEPS inspectmap::slam inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_slam_mono PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(slam wheel SOURCES wheel_test.cc
                DEPS inspectmap::slam inspectmap::baselines inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_slam_wheel PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(slam epipolar_grid SOURCES epipolar_grid_test.cc DEPS inspectmap::slam)
inspectmap_benchmark(slam epipolar_grid SOURCES epipolar_grid_benchmark.cc DEPS inspectmap::slam)
