# tests of lib/rgbd: accuracy on a simulated office-desk run and on the real TUM
# fr1/xyz slice, loss and recovery, and every bad input of issue 6.
inspectmap_test(rgbd rgbd_run SOURCES rgbd_run_test.cc
                DEPS inspectmap::rgbd inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_rgbd_rgbd_run PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(rgbd dense_depth SOURCES dense_depth_test.cc DEPS inspectmap::rgbd)
