# tests of lib/estimator: the sliding-window VIO on simulated replays of the real V1_01
# motion (still start, in motion), the real EuRoC V1_01 slice, failure handling and bad
# input of issue 15.
inspectmap_test(estimator vio SOURCES vio_test.cc
                DEPS inspectmap::estimator inspectmap::eval inspectmap::sim inspectmap::io
                     inspectmap_test_support opencv_imgcodecs opencv_core)
target_compile_definitions(test_estimator_vio PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
