# tests of lib/frontend: the semi-direct front end (sparse image alignment, feature
# alignment, the tracker) on a real EuRoC frame under known plane-induced warps.
inspectmap_test(frontend semi_direct SOURCES semi_direct_test.cc
                DEPS inspectmap::frontend inspectmap::features inspectmap::io inspectmap_test_support
                     opencv_core opencv_imgproc)
# The semi-direct tracker against KLT on the same frames (issue 16: goal <= 0.5x).
inspectmap_benchmark(frontend semi_direct SOURCES semi_direct_benchmark.cc
                     DEPS inspectmap::frontend inspectmap::features inspectmap::io opencv_core opencv_imgproc)
if(TARGET bench_frontend_semi_direct)
  target_compile_definitions(bench_frontend_semi_direct PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
# Stereo matching of the VIO's tracks (stereo + IMU) on a plane seen by a two-camera rig.
inspectmap_test(frontend stereo_matcher SOURCES stereo_matcher_test.cc
                DEPS inspectmap::frontend inspectmap::features inspectmap::io inspectmap_test_support
                     opencv_core opencv_imgproc)
