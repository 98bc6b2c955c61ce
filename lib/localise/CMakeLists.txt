# Localisation of a new run in a saved map (issue 19, docs/localise.md): tracking against
# the map's landmarks with the map fixed, relocalisation by bag of words, odometry spans
# re-attached.
inspectmap_module(localise
  SOURCES localise.cc
  PUBLIC_DEPS inspectmap::loop inspectmap::io inspectmap::features inspectmap::sensors
  PRIVATE_DEPS inspectmap::slam inspectmap::geometry opencv_core fmt::fmt)
