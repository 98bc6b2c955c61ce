inspectmap_module(geometry
  SOURCES align.cc triangulation.cc
  PUBLIC_DEPS Eigen3::Eigen inspectmap::util)
