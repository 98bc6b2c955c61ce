# tests of lib/features: homogenised ORB, uniformity, matching on the Oxford sets.
inspectmap_test(features orb_extractor SOURCES orb_extractor_test.cc
                DEPS inspectmap::features opencv_core opencv_features2d opencv_imgproc)
inspectmap_test(features matching SOURCES matching_test.cc
                DEPS inspectmap::features opencv_core opencv_features2d opencv_imgproc)
# Homogenised ORB, 1000 features on a 752x480 EuRoC image (issue 5: target <= 10 ms).
inspectmap_benchmark(features orb SOURCES orb_benchmark.cc
                     DEPS inspectmap::features opencv_core opencv_features2d)
if(TARGET bench_features_orb)
  target_compile_definitions(bench_features_orb PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
