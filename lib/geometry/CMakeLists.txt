inspectmap_module(geometry
  SOURCES geometry.cc
  PUBLIC_DEPS Eigen3::Eigen inspectmap::util)
