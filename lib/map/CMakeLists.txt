# The keyframe map and its versioned binary file (docs/formats.md "Map file").
inspectmap_module(map
  SOURCES map.cc
  PUBLIC_DEPS inspectmap::geometry inspectmap::util)
