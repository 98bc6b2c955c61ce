# Map exports: PLY, PCD (PCL), COLMAP, OctoMap, ROS occupancy grids, GeoJSON/KML
# (GeographicLib). docs/exports.md. OctoMap is public (export/octomap_export.h and
# export/grid.h name octomap::OcTree); PCL, OpenCV, GeographicLib and JSON stay private.
inspectmap_module(export
  SOURCES export_options.cc map_cloud.cc ply.cc pcd.cc colmap.cc octomap_export.cc grid.cc
          geo.cc export.cc
  PUBLIC_DEPS inspectmap::map inspectmap::io octomap
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc pcl_common pcl_io
               ${GeographicLib_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(inspectmap_export SYSTEM PRIVATE ${PCL_INCLUDE_DIRS}
                           ${GeographicLib_INCLUDE_DIRS})
