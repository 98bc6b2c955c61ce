# tests of lib/features: homogenised ORB, uniformity, matching on the Oxford sets.
inspectmap_test(features orb_extractor SOURCES orb_extractor_test.cc
                DEPS inspectmap::features opencv_core opencv_features2d opencv_imgproc)
inspectmap_test(features matching SOURCES matching_test.cc
                DEPS inspectmap::features opencv_core opencv_features2d opencv_imgproc)
# The Oxford benchmark's figures (plain, homogenised and control ORB on five sets).
inspectmap_test(features oxford_bench SOURCES oxford_bench_test.cc
                DEPS inspectmap::features opencv_core)
# Homogenised ORB, 1000 features on a 752x480 EuRoC image (issue 5: target <= 10 ms).
inspectmap_benchmark(features orb SOURCES orb_benchmark.cc
                     DEPS inspectmap::features opencv_core opencv_features2d)
if(TARGET bench_features_orb)
  target_compile_definitions(bench_features_orb PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
inspectmap_test(features point_tracker SOURCES point_tracker_test.cc
                DEPS inspectmap::features opencv_core opencv_imgproc)
# FAST grid + KLT, 150 tracks between 752x480 frames (issue 5: target <= 3 ms).
inspectmap_benchmark(features tracking SOURCES tracking_benchmark.cc
                     DEPS inspectmap::features opencv_core opencv_imgproc)
if(TARGET bench_features_tracking)
  target_compile_definitions(bench_features_tracking PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
inspectmap_test(features line_features SOURCES line_features_test.cc
                DEPS inspectmap::features opencv_core opencv_imgproc)
# LSD + LBD on a 752x480 frame (issue 5: target <= 15 ms).
inspectmap_benchmark(features lines SOURCES lines_benchmark.cc
                     DEPS inspectmap::features opencv_core opencv_imgproc)
if(TARGET bench_features_lines)
  target_compile_definitions(bench_features_lines PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
inspectmap_test(features robust_matching SOURCES robust_matching_test.cc
                DEPS inspectmap::features opencv_core opencv_features2d opencv_imgproc
                     opencv_calib3d)
# Rectified stereo matching (ORB-SLAM2 style row search + SAD sub-pixel refinement).
inspectmap_test(features stereo_matching SOURCES stereo_matching_test.cc
                DEPS inspectmap::features opencv_core opencv_imgproc opencv_calib3d)
# 1000 x 1000 keypoints on a 752x480 EuRoC frame (target well under 3 ms).
inspectmap_benchmark(features stereo SOURCES stereo_benchmark.cc
                     DEPS inspectmap::features opencv_core opencv_imgproc)
if(TARGET bench_features_stereo)
  target_compile_definitions(bench_features_stereo PRIVATE
      INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
endif()
# Two-view map initialisation (H / F model selection, pose, triangulation) on synthetic scenes.
inspectmap_test(features two_view_init SOURCES two_view_init_test.cc
                DEPS inspectmap::features opencv_core)
