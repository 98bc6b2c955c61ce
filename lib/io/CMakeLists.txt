inspectmap_module(io
  SOURCES trajectory.cc dataset.cc euroc_reader.cc tum_reader.cc kitti_reader.cc image_io.cc
          png_decode.cc dataset_summary.cc
  PUBLIC_DEPS inspectmap::sensors
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
               ${LIBDEFLATE_LIBRARY})
# Presets (TUM camera calibrations, ...) are read from the source tree's configs/
# unless INSPECTMAP_CONFIG_DIR is set at run time.
target_compile_definitions(inspectmap_io PRIVATE
    INSPECTMAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
