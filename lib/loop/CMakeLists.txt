# The offline back end of every system (issue 18): loop detection by bag of words,
# geometric verification, landmark fusion, the pose graph and the global BA over a run's
# map (docs/loop.md).
inspectmap_module(loop
  SOURCES map_matcher.cc refine.cc merge.cc colmap_bridge.cc
  PUBLIC_DEPS inspectmap::map inspectmap::io inspectmap::place inspectmap::slam inspectmap::sensors
  PRIVATE_DEPS inspectmap::export inspectmap::slam inspectmap::features inspectmap::sensors opencv_calib3d opencv_core fmt::fmt)
