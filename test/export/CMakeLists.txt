# A simulated box room (lib/sim) as a Map with depth keyframes: the known world the
# export tests and the benchmark check against.
add_library(inspectmap_test_room STATIC room_map.cc)
target_include_directories(inspectmap_test_room PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(inspectmap_test_room PUBLIC inspectmap::map inspectmap::sim
                      PRIVATE opencv_core opencv_imgcodecs opencv_imgproc)

inspectmap_test(export export SOURCES export_test.cc DEPS inspectmap::export inspectmap_test_room)
inspectmap_test(export cloud SOURCES cloud_test.cc
                DEPS inspectmap::export inspectmap_test_room pcl_common pcl_io)
target_include_directories(test_export_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
inspectmap_test(export octomap_grid SOURCES octomap_grid_test.cc
                DEPS inspectmap::export inspectmap_test_room yaml-cpp opencv_core opencv_imgcodecs)
inspectmap_test(export geo SOURCES geo_test.cc
                DEPS inspectmap::export ${GeographicLib_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(test_export_geo SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
# Checked by Debian's colmap (model_analyzer, model_converter); skipped without it.
inspectmap_test(export colmap SOURCES colmap_test.cc DEPS inspectmap::export inspectmap_test_room)
target_compile_definitions(test_export_colmap PRIVATE COLMAP_EXECUTABLE="${COLMAP_EXECUTABLE}")
# Export time of every format for ~50 keyframes of 640x480 depth and ~20k points
# (docs/exports.md).
inspectmap_benchmark(export export SOURCES export_benchmark.cc
                     DEPS inspectmap::export inspectmap_test_room)
