inspectmap_module(pipeline
  SOURCES pipeline.cc runner.cc run_report.cc batch.cc
  PUBLIC_DEPS inspectmap::util
  PRIVATE_DEPS inspectmap::eval yaml-cpp nlohmann_json::nlohmann_json)
# ${source_dir} of pipeline files, and the version and compiler in RUN/manifest.json.
target_compile_definitions(inspectmap_pipeline PRIVATE
    INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    INSPECTMAP_VERSION="${PROJECT_VERSION}"
    INSPECTMAP_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
