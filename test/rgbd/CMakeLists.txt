# tests of lib/rgbd: the dense depth alignment.
inspectmap_test(rgbd dense_depth SOURCES dense_depth_test.cc DEPS inspectmap::rgbd)
