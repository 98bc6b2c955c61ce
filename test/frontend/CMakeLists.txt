# tests of lib/frontend: the semi-direct front end (sparse image alignment, feature
# alignment, the tracker) on a real EuRoC frame under known plane-induced warps.
inspectmap_test(frontend semi_direct SOURCES semi_direct_test.cc
                DEPS inspectmap::frontend inspectmap::features inspectmap::io inspectmap_test_support
                     opencv_core opencv_imgproc)
